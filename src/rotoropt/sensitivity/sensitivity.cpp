#include "rotoropt/sensitivity/sensitivity.hpp"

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

Method parse_method(const std::string& name) {
  if (name == "direct") return Method::direct;
  if (name == "adjoint") return Method::adjoint;
  if (name == "auto") return Method::automatic;
  if (name == "fd") return Method::fd;
  if (name == "fd-central") return Method::fd_central;
  throw std::invalid_argument(
      fmt::format("unknown method '{}' (known: direct, adjoint, auto, fd, fd-central)", name));
}

std::string method_name(Method m) {
  switch (m) {
    case Method::direct:
      return "direct";
    case Method::adjoint:
      return "adjoint";
    case Method::automatic:
      return "auto";
    case Method::fd:
      return "fd";
    case Method::fd_central:
      return "fd-central";
  }
  throw std::invalid_argument("method_name: not a method");
}

int Sensitivity::index_of(const std::string& name) const {
  const auto it = std::find(functions.begin(), functions.end(), name);
  if (it == functions.end()) throw std::out_of_range(fmt::format("sensitivity: no function '{}'", name));
  return static_cast<int>(it - functions.begin());
}

Method choose_method(const std::vector<std::string>& functions, int variables, std::string& reason) {
  // Measured costs in units of one analysis with stability (docs/performance.md, "Adjoint", box beam):
  // direct: per variable a back-substitution and force-summation column, and with Floquet roots a
  // fixed part and a directional second derivative of the tangent at every Magnus point; adjoint: one
  // pull-back of the response (a little more per function), and with roots one forward-over-forward
  // pass at every Magnus point shared by the roots (plus a sweep per root).
  constexpr double kDirectResponse = 0.1, kDirectResponsePerVariable = 0.015;
  constexpr double kDirectFloquet = 1.25, kDirectFloquetPerVariable = 0.21;
  constexpr double kAdjointResponse = 0.4, kAdjointResponsePerFunction = 0.03;
  constexpr double kAdjointFloquet = 7.6, kAdjointPerRoot = 0.55, kAdjointPerVariable = 0.001;
  std::vector<std::string> labels;
  int state_functions = 0;
  for (const std::string& f : functions) {
    if (is_stability_function(f)) {
      const std::string label = f.rfind("alpha_", 0) == 0 ? f.substr(6) : f.substr(11);
      if (std::find(labels.begin(), labels.end(), label) == labels.end()) labels.push_back(label);
    }
    // Frequencies and autorotation are structure-only: element-local in both methods.
    if (!(f.rfind("omega_", 0) == 0 && !is_stability_function(f)) && f != "autorotation") ++state_functions;
  }
  const int roots = static_cast<int>(labels.size());
  const bool response = state_functions > 0;
  const double direct = (response ? kDirectResponse + kDirectResponsePerVariable * variables : 0.0) +
                        (roots > 0 ? kDirectFloquet + kDirectFloquetPerVariable * variables : 0.0);
  const double adjoint = (response ? kAdjointResponse + kAdjointResponsePerFunction * state_functions : 0.0) +
                         (roots > 0 ? kAdjointFloquet + kAdjointPerRoot * roots : 0.0) +
                         kAdjointPerVariable * variables;
  const Method m = adjoint < direct ? Method::adjoint : Method::direct;
  reason = fmt::format(
      "auto: {} ({} variables, {} Floquet roots; estimated cost in analyses: direct {:.2f}, adjoint {:.2f})",
      method_name(m), variables, roots, direct, adjoint);
  return m;
}

namespace {

std::vector<std::string> checked_functions(const SensitivityOptions& options) {
  const std::vector<std::string>& asked = options.functions;
  for (std::size_t k = 0; k < asked.size(); ++k)
    if (std::find(asked.begin(), asked.begin() + static_cast<std::ptrdiff_t>(k), asked[k]) !=
        asked.begin() + static_cast<std::ptrdiff_t>(k))
      throw InputError(fmt::format("sensitivity: --functions: '{}' is named twice", asked[k]));
  return asked;
}

bool needs_stability(const std::vector<std::string>& asked) {
  return asked.empty() || std::any_of(asked.begin(), asked.end(), is_stability_function);
}

// Everything after the baseline analysis (s.analysis, s.analyses and the "analysis" timing are set).
void differentiate(const pipeline::Problem& problem, const section::DesignSpace& space,
                   const Eigen::VectorXd& x, const SensitivityOptions& options, Sensitivity& s,
                   Clock::time_point start) {
  const std::vector<std::string>& asked = options.functions;
  s.method = method_name(options.method);
  s.design_variables = space.names();
  // The names depend on the modal basis, so they are checked against the baseline analysis.
  FunctionTable table = function_values(s.analysis);
  if (asked.empty()) {
    s.functions = std::move(table.names);
    s.values = std::move(table.values);
  } else {
    s.functions = asked;
    s.values.resize(static_cast<Eigen::Index>(asked.size()));
    for (std::size_t k = 0; k < asked.size(); ++k) {
      const auto it = std::find(table.names.begin(), table.names.end(), asked[k]);
      if (it == table.names.end())
        throw InputError(fmt::format("sensitivity: --functions: unknown function '{}' (known: {})", asked[k],
                                     fmt::join(function_names(problem, s.analysis, true), ", ")));
      s.values[static_cast<Eigen::Index>(k)] = table.values[it - table.names.begin()];
    }
  }

  const Clock::time_point gradient_start = Clock::now();
  Method method = options.method;
  if (method == Method::automatic) {
    method = choose_method(s.functions, space.size(), s.method_reason);
    s.method = method_name(method);
  }
  if (method == Method::direct || method == Method::adjoint) {
    std::vector<int> variables;
    for (const section::FreeVariable& v : space.variables()) variables.push_back(v.index);
    s.gradient = method == Method::direct
                     ? direct_gradient(problem, s.analysis, variables, s.functions, s.timing_s)
                     : adjoint_gradient(problem, s.analysis, variables, s.functions, s.timing_s);
  } else {
    // Finite differences converge their analyses more tightly than the case asks (noise / step).
    FiniteDifferenceResult r =
        finite_difference_gradient(finite_difference_problem(problem, options.fd_tolerance), space, x,
                                   s.analysis, s.functions, method == Method::fd_central, options.fd_step);
    s.gradient = std::move(r.gradient);
    s.analyses += r.analyses;
  }
  s.timing_s.emplace_back("sensitivity", seconds_since(gradient_start));
  s.timing_s.emplace_back("total", seconds_since(start));
}

void check_size(const section::DesignSpace& space, const Eigen::VectorXd& x) {
  if (x.size() != space.size())
    throw std::invalid_argument(fmt::format(
        "sensitivity: x has {} entries, the design space has {} free variables", x.size(), space.size()));
}

}  // namespace

Sensitivity evaluate(const pipeline::Problem& problem, const section::DesignSpace& space,
                     const Eigen::VectorXd& x, const SensitivityOptions& options) {
  const Clock::time_point start = Clock::now();
  check_size(space, x);
  const std::vector<std::string> asked = checked_functions(options);
  Sensitivity s;
  // The baseline keeps its factorized tangent: the direct method's back-substitutions (Eq. 8) and the
  // finite differences' warm start both use it.
  s.analysis = pipeline::run(problem, space.full_design(x), {true, needs_stability(asked), true});
  s.analyses = 1;
  s.timing_s.emplace_back("analysis", seconds_since(start));
  differentiate(problem, space, x, options, s, start);
  return s;
}

Sensitivity evaluate(const pipeline::Problem& problem, const section::DesignSpace& space,
                     const Eigen::VectorXd& x, const SensitivityOptions& options,
                     pipeline::Analysis analysis) {
  const Clock::time_point start = Clock::now();
  check_size(space, x);
  const std::vector<std::string> asked = checked_functions(options);
  if (!analysis.response || !analysis.response->lu.rows() || (needs_stability(asked) && !analysis.stability))
    throw std::invalid_argument(
        "sensitivity: the given analysis lacks the kept tangent or the stability stage the functions need");
  Sensitivity s;
  s.analysis = std::move(analysis);
  s.analyses = 0;
  differentiate(problem, space, x, options, s, start);
  return s;
}

}  // namespace rotoropt::sensitivity
