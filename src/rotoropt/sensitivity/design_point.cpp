#include "rotoropt/sensitivity/design_point.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <chrono>
#include <stdexcept>

#include "rotoropt/core/errors.hpp"
#include "rotoropt/sensitivity/adjoint.hpp"
#include "rotoropt/sensitivity/direct.hpp"
#include "rotoropt/sensitivity/finite_difference.hpp"
#include "rotoropt/sensitivity/functions.hpp"

namespace rotoropt::sensitivity {

namespace {
using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}
}  // namespace

DesignPoint::DesignPoint(const pipeline::Problem& problem, const section::DesignSpace& space,
                         const Eigen::VectorXd& x, bool stability, const pipeline::WarmStart* warm,
                         bool keep_tangent)
    : problem_(&problem), space_(&space), x_(x) {
  const Clock::time_point start = Clock::now();
  if (x.size() != space.size())
    throw std::invalid_argument(fmt::format(
        "sensitivity: x has {} entries, the design space has {} free variables", x.size(), space.size()));
  analysis_ = pipeline::run(problem, space.full_design(x), {true, stability, keep_tangent}, warm);
  analysis_s_ = seconds_since(start);
  timing_.emplace_back("analysis", analysis_s_);
}

std::vector<FunctionId> DesignPoint::function_ids(const std::vector<std::string>& names) const {
  if (names.empty()) return sensitivity::function_ids(analysis_, analysis_.stability.has_value());
  std::vector<FunctionId> ids;
  for (std::size_t k = 0; k < names.size(); ++k) {
    if (std::find(names.begin(), names.begin() + static_cast<std::ptrdiff_t>(k), names[k]) !=
        names.begin() + static_cast<std::ptrdiff_t>(k))
      throw InputError(fmt::format("sensitivity: --functions: '{}' is named twice", names[k]));
  }
  for (const std::string& name : names) {
    const std::optional<FunctionId> id = parse_function(name);
    if (!id || !value_of(analysis_, *id))
      throw InputError(fmt::format("sensitivity: --functions: unknown function '{}' (known: {})", name,
                                   fmt::join(function_names(*problem_, analysis_, true), ", ")));
    ids.push_back(*id);
  }
  return ids;
}

Eigen::VectorXd DesignPoint::values(const std::vector<FunctionId>& ids) const {
  Eigen::VectorXd v(static_cast<Eigen::Index>(ids.size()));
  for (std::size_t k = 0; k < ids.size(); ++k) {
    const std::optional<double> f = value_of(analysis_, ids[k]);
    if (!f)
      throw ConvergenceError(fmt::format("sensitivity: the analysis at this design has no function '{}'",
                                         function_name(ids[k])));
    v[static_cast<Eigen::Index>(k)] = *f;
  }
  return v;
}

Gradients DesignPoint::gradients(const std::vector<FunctionId>& ids, Method method,
                                 const GradientOptions& options) {
  const pipeline::Analysis& a = analysis_;
  if (!a.response || !a.response->lu.rows() || (any_root(ids) && !a.stability))
    throw std::invalid_argument(
        "sensitivity: the analysis lacks the kept tangent or the stability stage the functions need");
  const Clock::time_point start = Clock::now();
  Gradients g;
  g.method = method == Method::automatic ? choose_method(ids, space_->size(), g.method_reason) : method;
  if (g.method == Method::direct || g.method == Method::adjoint) {
    std::vector<int> variables;
    for (const section::FreeVariable& v : space_->variables()) variables.push_back(v.index);
    g.gradient = g.method == Method::direct ? direct_gradient(*problem_, a, variables, ids, timing_)
                                            : adjoint_gradient(*problem_, a, variables, ids, timing_);
  } else {
    // Finite differences converge their analyses more tightly than the case asks (noise / step).
    FiniteDifferenceResult r =
        finite_difference_gradient(finite_difference_problem(*problem_, options.fd_tolerance), *this, ids,
                                   g.method == Method::fd_central, options.fd_step);
    g.gradient = std::move(r.gradient);
    g.analyses = r.analyses;
  }
  timing_.emplace_back("sensitivity", seconds_since(start));
  return g;
}

Timing with_total(Timing timing) {
  double total = 0.0;
  bool gradient = false;
  for (const auto& [stage, seconds] : timing) {
    if (stage == "analysis") total += seconds;
    if (stage == "sensitivity") total += seconds, gradient = true;
  }
  if (gradient) timing.emplace_back("total", total);
  return timing;
}

Timing DesignPoint::take_timing() {
  Timing out = std::move(timing_);
  timing_.clear();
  return with_total(std::move(out));
}

}  // namespace rotoropt::sensitivity
