#include "rotoropt/sensitivity/finite_difference.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "rotoropt/core/errors.hpp"
#include "rotoropt/sensitivity/functions.hpp"

namespace rotoropt::sensitivity {

namespace {

// Values of the requested functions at `a`; ConvergenceError naming the function and the variable
// if `a` lacks one (a Floquet root not identified at the perturbed design).
Eigen::VectorXd values_of(const pipeline::Analysis& a, const std::vector<FunctionId>& functions,
                          const std::string& variable) {
  Eigen::VectorXd v(static_cast<Eigen::Index>(functions.size()));
  for (std::size_t k = 0; k < functions.size(); ++k) {
    const std::optional<double> f = value_of(a, functions[k]);
    if (!f) {
      const bool root = is_root(functions[k]);
      throw ConvergenceError(
          fmt::format("finite differences: {} '{}' is missing from the analysis with {} perturbed{}",
                      root ? "Floquet root function" : "function", function_name(functions[k]), variable,
                      root ? " (the root was not identified there)" : " (its modal basis differs)"));
    }
    v[static_cast<Eigen::Index>(k)] = *f;
  }
  return v;
}

}  // namespace

pipeline::Problem finite_difference_problem(const pipeline::Problem& problem, double tolerance) {
  if (!(tolerance > 0.0))
    throw std::invalid_argument(fmt::format("finite differences: tolerance {} is not positive", tolerance));
  pipeline::Problem p = problem;
  if (!(p.settings.tolerance > 0.0 && p.settings.tolerance <= tolerance)) p.settings.tolerance = tolerance;
  return p;
}

Eigen::VectorXd perturbed_values(const pipeline::Problem& problem, const DesignPoint& base,
                                 const pipeline::WarmStart& warm, const Eigen::VectorXd& x,
                                 const std::vector<FunctionId>& ids, const std::string& variable) {
  const bool stability = base.analysis().stability.has_value() && any_root(ids);
  auto point = [&]() -> DesignPoint {
    try {
      return DesignPoint(problem, base.space(), x, stability, &warm, false);
    } catch (const std::invalid_argument&) {
      // A mode crossing within the step reorders the modal basis, which the warm start cannot follow.
      return DesignPoint(problem, base.space(), x, stability, nullptr, false);
    }
  };
  return values_of(point().analysis(), ids, variable);
}

FiniteDifferenceResult finite_difference_gradient(const pipeline::Problem& problem, const DesignPoint& base,
                                                  const std::vector<FunctionId>& functions, bool central,
                                                  double step) {
  const section::DesignSpace& space = base.space();
  const Eigen::VectorXd& x = base.x();
  const pipeline::Analysis& a = base.analysis();
  if (!x.allFinite()) throw std::invalid_argument("finite differences: non-finite entries in x");
  if (!(step > 0.0) || !std::isfinite(step))
    throw std::invalid_argument(fmt::format("finite differences: the step must be positive (got {})", step));
  const bool stability = any_root(functions);
  if (stability && !a.stability)
    throw std::invalid_argument("finite differences: Floquet roots asked for, but the baseline has none");
  for (const FunctionId& f : functions)
    if (!value_of(a, f))
      throw std::invalid_argument(
          fmt::format("finite differences: the baseline has no function '{}'", function_name(f)));
  // One warm start for all perturbed points; they need no tangent at their solution.
  const pipeline::WarmStart warm = pipeline::warm_start(a);
  FiniteDifferenceResult out;
  // Forward differences need the baseline values to the perturbed analyses' tolerance: a baseline
  // converged more loosely is re-converged from itself (one modified-Newton step, no new tangent).
  Eigen::VectorXd f0;
  if (!central) {
    const double tol = problem.settings.tolerance;
    if (a.response->response_residual < tol && a.response->trim_residual < tol) {
      f0 = values_of(a, functions, "");
    } else {
      f0 =
          values_of(DesignPoint(problem, space, x, stability, &warm, false).analysis(), functions, "nothing");
      ++out.analyses;
    }
  }
  const std::vector<std::string> names = space.names();

  out.gradient.resize(static_cast<Eigen::Index>(functions.size()), space.size());
  Eigen::VectorXd xp = x;
  // The functions at x with free variable i moved by dx; returns the step actually taken (exactly
  // representable, so that the quotient has no round-off from the step).
  auto values_at = [&](int i, double dx, Eigen::VectorXd& f) {
    xp[i] = x[i] + dx;
    const double taken = xp[i] - x[i];
    if (taken == 0.0)
      throw std::invalid_argument(fmt::format("finite differences: the step {} vanishes against {} = {}", dx,
                                              names[static_cast<std::size_t>(i)], x[i]));
    f = perturbed_values(problem, base, warm, xp, functions, names[static_cast<std::size_t>(i)]);
    ++out.analyses;
    xp[i] = x[i];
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
