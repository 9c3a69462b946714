#include "rotoropt/sensitivity/finite_difference.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "rotoropt/core/errors.hpp"
#include "rotoropt/sensitivity/functions.hpp"

namespace rotoropt::sensitivity {

namespace {

// Where each requested function sits in a function table. The tables of perturbed analyses usually
// list the same names in the same order, so the last place found is tried first.
class FunctionLookup {
 public:
  explicit FunctionLookup(const std::vector<std::string>& functions)
      : functions_(functions), place_(functions.size(), 0) {}

  // Values of the requested functions in `t`; ConvergenceError naming the function and the variable
  // if `t` lacks one (a Floquet root not identified at the perturbed design).
  Eigen::VectorXd values(const FunctionTable& t, const std::string& variable) {
    Eigen::VectorXd v(static_cast<Eigen::Index>(functions_.size()));
    for (std::size_t k = 0; k < functions_.size(); ++k) {
      std::size_t& p = place_[k];
      if (p >= t.names.size() || t.names[p] != functions_[k]) {
        const auto it = std::find(t.names.begin(), t.names.end(), functions_[k]);
        if (it == t.names.end()) {
          const bool root = is_stability_function(functions_[k]);
          throw ConvergenceError(
              fmt::format("finite differences: {} '{}' is missing from the analysis with {} perturbed{}",
                          root ? "Floquet root function" : "function", functions_[k], variable,
                          root ? " (the root was not identified there)" : " (its modal basis differs)"));
        }
        p = static_cast<std::size_t>(it - t.names.begin());
      }
      v[static_cast<Eigen::Index>(k)] = t.values[static_cast<Eigen::Index>(p)];
    }
    return v;
  }

 private:
  const std::vector<std::string>& functions_;
  std::vector<std::size_t> place_;
};

}  // namespace

pipeline::Problem finite_difference_problem(const pipeline::Problem& problem, double tolerance) {
  if (!(tolerance > 0.0))
    throw std::invalid_argument(fmt::format("finite differences: tolerance {} is not positive", tolerance));
  pipeline::Problem p = problem;
  if (!(p.settings.tolerance > 0.0 && p.settings.tolerance <= tolerance)) p.settings.tolerance = tolerance;
  return p;
}

FiniteDifferenceResult finite_difference_gradient(const pipeline::Problem& problem,
                                                  const section::DesignSpace& space, const Eigen::VectorXd& x,
                                                  const pipeline::Analysis& base,
                                                  const std::vector<std::string>& functions, bool central,
                                                  double step) {
  if (x.size() != space.size())
    throw std::invalid_argument(
        fmt::format("finite differences: x has {} entries, the design space {}", x.size(), space.size()));
  if (!x.allFinite()) throw std::invalid_argument("finite differences: non-finite entries in x");
  if (!(step > 0.0) || !std::isfinite(step))
    throw std::invalid_argument(fmt::format("finite differences: the step must be positive (got {})", step));
  const bool stability = std::any_of(functions.begin(), functions.end(), is_stability_function);
  if (stability && !base.stability)
    throw std::invalid_argument("finite differences: Floquet roots asked for, but the baseline has none");

  FunctionLookup lookup(functions);
  const FunctionTable t0 = function_values(base);
  for (const std::string& f : functions)
    if (std::find(t0.names.begin(), t0.names.end(), f) == t0.names.end())
      throw std::invalid_argument(fmt::format("finite differences: the baseline has no function '{}'", f));
  // One warm start for all perturbed analyses; they need no tangent at their solution.
  const pipeline::WarmStart warm = pipeline::warm_start(base);
  const pipeline::Options options{true, stability, false};
  FiniteDifferenceResult out;
  // Forward differences need the baseline values to the perturbed analyses' tolerance: a baseline
  // converged more loosely is re-converged from itself (one modified-Newton step, no new tangent).
  Eigen::VectorXd f0;
  if (!central) {
    const double tol = problem.settings.tolerance;
    if (base.response->response_residual < tol && base.response->trim_residual < tol) {
      f0 = lookup.values(t0, "");
    } else {
      f0 = lookup.values(function_values(pipeline::run(problem, base.design, options, &warm)), "nothing");
      ++out.analyses;
    }
  }
  const std::vector<std::string> names = space.names();

  out.gradient.resize(static_cast<Eigen::Index>(functions.size()), space.size());
  Eigen::VectorXd xp = x;
  auto analysis_at = [&]() -> pipeline::Analysis {
    try {
      return pipeline::run(problem, space.full_design(xp), options, &warm);
    } catch (const std::invalid_argument&) {
      // A mode crossing within the step reorders the modal basis, which the warm start cannot follow.
      return pipeline::run(problem, space.full_design(xp), options);
    }
  };
  // The functions at x with free variable i moved by dx; returns the step actually taken (exactly
  // representable, so that the quotient has no round-off from the step).
  auto values_at = [&](int i, double dx, Eigen::VectorXd& f) {
    xp[i] = x[i] + dx;
    const double taken = xp[i] - x[i];
    if (taken == 0.0)
      throw std::invalid_argument(fmt::format("finite differences: the step {} vanishes against {} = {}", dx,
                                              names[static_cast<std::size_t>(i)], x[i]));
    const pipeline::Analysis a = analysis_at();
    ++out.analyses;
    xp[i] = x[i];
    f = lookup.values(function_values(a), names[static_cast<std::size_t>(i)]);
    return taken;
  };
  const Eigen::VectorXd scale = space.scale();
  Eigen::VectorXd fp, fm;
  for (int i = 0; i < space.size(); ++i) {
    const double h = step * scale[i];
    const double hp = values_at(i, h, fp);
    if (central) {
      const double hm = values_at(i, -h, fm);
      out.gradient.col(i) = (fp - fm) / (hp - hm);
    } else {
      out.gradient.col(i) = (fp - f0) / hp;
    }
  }
  return out;
}

}  // namespace rotoropt::sensitivity
