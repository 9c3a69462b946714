// The step-choosing gradient checker (gradient_check.hpp; docs/sensitivity.md, "Checking a gradient").
#include "rotoropt/sensitivity/gradient_check.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace rotoropt::sensitivity {

namespace {

constexpr double kEps = std::numeric_limits<double>::epsilon();
// The factor that makes the estimated error of a difference a bound of it (a sample of random
// round-off can fall below its typical size).
constexpr double kSafety = 4.0;

std::string variable_label(const GradientCheckOptions& options, Eigen::Index j) {
  const auto u = static_cast<std::size_t>(j);
  if (u < options.variable_names.size()) return options.variable_names[u];
  return fmt::format("x[{}]", j);
}

void validate(const Eigen::VectorXd& x, const Eigen::VectorXd& scale, const Eigen::MatrixXd& analytic,
              const GradientCheckOptions& options) {
  if (scale.size() != x.size() || analytic.cols() != x.size())
    throw std::invalid_argument(
        fmt::format("gradient check: {} variables, {} scales and an analytic gradient of {} columns",
                    x.size(), scale.size(), analytic.cols()));
  if (!options.variable_names.empty() && options.variable_names.size() != static_cast<std::size_t>(x.size()))
    throw std::invalid_argument(fmt::format("gradient check: {} variable names for {} variables",
                                            options.variable_names.size(), x.size()));
  if (options.absolute_floor.size() > 0 && options.absolute_floor.size() != analytic.rows())
    throw std::invalid_argument(fmt::format("gradient check: {} absolute floors for {} functions",
                                            options.absolute_floor.size(), analytic.rows()));
  if (options.absolute_floor.size() > 0 && !(options.absolute_floor.array() >= 0.0).all())
    throw std::invalid_argument("gradient check: an absolute floor is negative or not a number");
  if (options.steps.empty()) throw std::invalid_argument("gradient check: the step ladder is empty");
  for (std::size_t k = 0; k < options.steps.size(); ++k) {
    const double s = options.steps[k];
    if (!(std::isfinite(s) && s > 0.0) || (k > 0 && !(s < options.steps[k - 1])))
      throw std::invalid_argument(fmt::format(
          "gradient check: the step ladder must be positive and strictly decreasing (step {} is {})", k, s));
  }
  if (!(options.tolerance > 0.0) || !std::isfinite(options.tolerance))
    throw std::invalid_argument(
        fmt::format("gradient check: tolerance {} is not positive", options.tolerance));
  if (!(options.floor >= 0.0) || !std::isfinite(options.floor))
    throw std::invalid_argument(fmt::format("gradient check: floor {} is negative", options.floor));
  for (Eigen::Index j = 0; j < x.size(); ++j) {
    if (!std::isfinite(x[j]))
      throw std::invalid_argument(
          fmt::format("gradient check: {} = {} is not finite", variable_label(options, j), x[j]));
    if (!(std::isfinite(scale[j]) && scale[j] > 0.0))
      throw std::invalid_argument(fmt::format("gradient check: the scale of {} is {}, not positive",
                                              variable_label(options, j), scale[j]));
  }
  if (!analytic.allFinite())
    throw std::invalid_argument("gradient check: the analytic gradient is not finite");
}

// One rung of the ladder for one variable: the central quotient D(h) of every function and the
// round-off bound of f there, ε max(|f(x+h)|, |f(x−h)|) / h.
struct Rung {
  double h = 0.0;  // half the actual distance between the two points
  Eigen::VectorXd quotient;
  Eigen::VectorXd roundoff;
};

// The Richardson extrapolation of the central quotients of rungs a and a + 1 (whose truncation error
// is c₂h² + c₄h⁴ + …), E = (r² D(h_{a+1}) − D(h_a)) / (r² − 1), r = h_a / h_{a+1}, and the round-off
// bound carried into it, (r² ρ_{a+1} + ρ_a) / (r² − 1).
struct Estimate {
  Eigen::VectorXd value;
  Eigen::VectorXd roundoff;
};

Estimate richardson(const Rung& coarse, const Rung& fine) {
  const double r2 = (coarse.h / fine.h) * (coarse.h / fine.h);
  return {(r2 * fine.quotient - coarse.quotient) / (r2 - 1.0),
          (r2 * fine.roundoff + coarse.roundoff) / (r2 - 1.0)};
}

// The chosen estimate of one entry.
struct Choice {
  double value = 0.0;
  double step = 0.0;
  double noise = 0.0;
};

// Choose among the Richardson extrapolations E_a of neighbouring rungs (docs/sensitivity.md, "Checking
// a gradient"). Round-off of f of size δ gives D(h_k) an error of about δ / h_k, E_a one of κ_a δ and
// the change c_b = |E_b − E_{b+1}| one of λ_b δ (κ, λ from the Richardson weights; E_b and E_{b+1}
// share a rung). Going down the ladder the changes first fall (truncation, as h⁴) and then rise
// (round-off, as 1/h): from the first change not exceeded by the next (at the latest the last but
// one), each c_b / λ_b is a sample of δ, and their largest is the estimate δ̂. The noise of E_a is
//   kSafety × (c_a + κ_a δ̂) + (round-off bound of f carried into E_a),
// c_a being its change against the next finer estimate (the last: against the one before), which is
// its own error where truncation dominates, the finer estimate being better by r⁴. The estimate of
// least noise is taken. (kSafety = 4: with uniform noise on f, the noise so estimated fell below the
// actual error of the chosen estimate in at most 1 in 400 noise-dominated entries and about 1 in 100
// where truncation and round-off balance, in a simulation of 4000 draws per case; the test with fifty
// noises holds it to 3 in 300.)
Choice choose(const std::vector<Rung>& rungs, const std::vector<Estimate>& estimates, Eigen::Index i) {
  const std::size_t count = estimates.size();
  if (rungs.size() == 1) return {rungs[0].quotient[i], rungs[0].h, rungs[0].roundoff[i]};
  if (count == 1)  // two rungs: the only check on E_0 is the finer quotient
    return {estimates[0].value[i], rungs[0].h,
            kSafety * std::abs(estimates[0].value[i] - rungs[1].quotient[i]) + estimates[0].roundoff[i]};

  // Noise gains of E_a and of E_b − E_{b+1} per unit δ, with D(h_k) carrying δ / h_k.
  std::vector<double> kappa(count), lambda(count - 1);
  std::vector<double> w_coarse(count), w_fine(count);  // E_a = w_fine D_{a+1} − w_coarse D_a
  for (std::size_t a = 0; a < count; ++a) {
    const double r2 = (rungs[a].h / rungs[a + 1].h) * (rungs[a].h / rungs[a + 1].h);
    w_coarse[a] = 1.0 / (r2 - 1.0);
    w_fine[a] = r2 / (r2 - 1.0);
    kappa[a] = std::hypot(w_fine[a] / rungs[a + 1].h, w_coarse[a] / rungs[a].h);
  }
  for (std::size_t b = 0; b + 1 < count; ++b) {
    const double c0 = w_coarse[b] / rungs[b].h;
    const double c1 = (w_fine[b] + w_coarse[b + 1]) / rungs[b + 1].h;
    const double c2 = w_fine[b + 1] / rungs[b + 2].h;
    lambda[b] = std::sqrt(c0 * c0 + c1 * c1 + c2 * c2);
  }
  std::vector<double> change(count - 1);
  for (std::size_t b = 0; b + 1 < count; ++b)
    change[b] = std::abs(estimates[b].value[i] - estimates[b + 1].value[i]);
  // The bottom of the V: the first change not exceeded by the next (at most the last but one).
  std::size_t bottom = change.size() - 1;
  for (std::size_t b = 0; b + 1 < change.size(); ++b)
    if (change[b + 1] >= change[b]) {
      bottom = b;
      break;
    }
  bottom = std::min(bottom, change.size() >= 2 ? change.size() - 2 : 0);
  double delta = 0.0;
  for (std::size_t b = bottom; b < change.size(); ++b) delta = std::max(delta, change[b] / lambda[b]);

  Choice best{0.0, 0.0, std::numeric_limits<double>::infinity()};
  for (std::size_t a = 0; a < count; ++a) {
    const double c = change[std::min(a, count - 2)];
    const double noise = kSafety * (c + kappa[a] * delta) + estimates[a].roundoff[i];
    if (noise < best.noise) best = {estimates[a].value[i], rungs[a].h, noise};  // a tie keeps the larger step
  }
  return best;
}

}  // namespace

GradientCheck check_gradient(const std::function<Eigen::VectorXd(const Eigen::VectorXd&)>& f,
                             const Eigen::VectorXd& x, const Eigen::VectorXd& scale,
                             const Eigen::MatrixXd& analytic, const GradientCheckOptions& options) {
  validate(x, scale, analytic, options);
  const Eigen::Index m = analytic.rows(), n = x.size();
  const auto ladder = static_cast<int>(options.steps.size());

  GradientCheck out;
  out.analytic = analytic;
  out.difference = Eigen::MatrixXd::Zero(m, n);
  out.step = Eigen::MatrixXd::Zero(m, n);
  out.noise = Eigen::MatrixXd::Zero(m, n);
  out.error = Eigen::MatrixXd::Zero(m, n);
  out.failed = Eigen::Matrix<bool, Eigen::Dynamic, Eigen::Dynamic>::Constant(m, n, false);

  // floor_i: the absolute scale of an entry of function i too small to compare relatively.
  Eigen::VectorXd floor_i = Eigen::VectorXd::Zero(m);
  if (n > 0) floor_i = options.floor * analytic.cwiseAbs().rowwise().maxCoeff();
  if (options.absolute_floor.size() > 0) floor_i = floor_i.cwiseMax(options.absolute_floor);

  const auto evaluate = [&](const Eigen::VectorXd& point, Eigen::Index j, double h) {
    Eigen::VectorXd v = f(point);
    ++out.evaluations;
    if (v.size() != m)
      throw std::invalid_argument(
          fmt::format("gradient check: f returned {} values for {} analytic rows ({} perturbed by {:+.3g})",
                      v.size(), m, variable_label(options, j), h));
    for (Eigen::Index i = 0; i < m; ++i)
      if (!std::isfinite(v[i]))
        throw std::invalid_argument(
            fmt::format("gradient check: f[{}] = {} is not finite with {} perturbed by {:+.3g}", i, v[i],
                        variable_label(options, j), h));
    return v;
  };

  for (Eigen::Index j = 0; j < n; ++j) {
    std::vector<Rung> rungs;
    rungs.reserve(options.steps.size());
    std::vector<bool> settled(static_cast<std::size_t>(m), false);
    for (int k = 0; k < ladder; ++k) {
      const double h = scale[j] * options.steps[static_cast<std::size_t>(k)];
      Eigen::VectorXd plus = x, minus = x;
      plus[j] += h;
      minus[j] -= h;
      const double span = plus[j] - minus[j];  // the step actually taken, after rounding of x ± h
      if (!(span > 0.0))
        throw std::invalid_argument(fmt::format("gradient check: step {:.3g} vanishes against {} = {}", h,
                                                variable_label(options, j), x[j]));
      const Eigen::VectorXd fp = evaluate(plus, j, h);
      const Eigen::VectorXd fm = evaluate(minus, j, -h);
      rungs.push_back(
          {0.5 * span, (fp - fm) / span, kEps * fp.cwiseAbs().cwiseMax(fm.cwiseAbs()) / (0.5 * span)});
      if (!options.adaptive || k < 2) continue;
      // Settled: the two newest extrapolations agree within tolerance / 10.
      const Estimate older =
          richardson(rungs[static_cast<std::size_t>(k - 2)], rungs[static_cast<std::size_t>(k - 1)]);
      const Estimate newer =
          richardson(rungs[static_cast<std::size_t>(k - 1)], rungs[static_cast<std::size_t>(k)]);
      bool all = true;
      for (Eigen::Index i = 0; i < m; ++i) {
        const auto u = static_cast<std::size_t>(i);
        if (!settled[u])
          settled[u] = std::abs(newer.value[i] - older.value[i]) <=
                       0.1 * options.tolerance * std::max(std::abs(newer.value[i]), floor_i[i]);
        all = all && settled[u];
      }
      if (all) break;
    }

    std::vector<Estimate> estimates;
    for (std::size_t a = 0; a + 1 < rungs.size(); ++a)
      estimates.push_back(richardson(rungs[a], rungs[a + 1]));
    for (Eigen::Index i = 0; i < m; ++i) {
      const Choice c = choose(rungs, estimates, i);
      const double d = c.value;
      const double g = analytic(i, j);
      const double disagreement = std::abs(g - d);
      const double size = std::max({std::abs(g), std::abs(d), floor_i[i]});
      out.difference(i, j) = d;
      out.step(i, j) = c.step;
      out.noise(i, j) = c.noise;
      out.error(i, j) = disagreement > 0.0 ? disagreement / size : 0.0;
      out.failed(i, j) = out.error(i, j) > options.tolerance && disagreement > c.noise;
    }
  }
  return out;
}

}  // namespace rotoropt::sensitivity
