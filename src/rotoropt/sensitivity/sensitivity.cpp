#include "rotoropt/sensitivity/sensitivity.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <stdexcept>

#include "rotoropt/core/errors.hpp"
#include "rotoropt/sensitivity/design_point.hpp"
#include "rotoropt/sensitivity/functions.hpp"

namespace rotoropt::sensitivity {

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
  return choose_method(parse_functions(functions), variables, reason);
}

Method choose_method(const std::vector<FunctionId>& functions, int variables, std::string& reason) {
  // Measured costs in units of one analysis with stability (docs/performance.md, "Cost model", box
  // beam, 24 Floquet samples, 64 Magnus steps): direct: per variable a back-substitution and
  // force-summation column, and with Floquet roots a fixed part and a directional second derivative of
  // the tangent at every sample; adjoint: one taped pull-back of the response for all functions,
  // and with roots one taped Jet pass at every sample (core/jet_tape.hpp) and per root its reverse
  // sweeps (α and ω), the Magnus sweeps and the Fréchet derivatives.
  constexpr double kDirectResponse = 0.16, kDirectResponsePerVariable = 0.024;
  constexpr double kDirectFloquet = 0.62, kDirectFloquetPerVariable = 0.07;
  constexpr double kAdjointResponse = 0.41, kAdjointResponsePerFunction = 0.005;
  constexpr double kAdjointFloquet = 0.28, kAdjointPerRoot = 0.30, kAdjointPerVariable = 0.0016;
  const std::vector<std::string> labels = root_labels(functions);
  // Frequencies and autorotation are structure-only: element-local in both methods.
  const int state_functions = static_cast<int>(std::count_if(
      functions.begin(), functions.end(), [](const FunctionId& f) { return !is_structural(f); }));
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

Sensitivity evaluate(const pipeline::Problem& problem, const section::DesignSpace& space,
                     const Eigen::VectorXd& x, const SensitivityOptions& options) {
  const std::vector<std::string>& asked = options.functions;
  const bool stability = asked.empty() || std::any_of(asked.begin(), asked.end(), is_stability_function);
  DesignPoint point(problem, space, x, stability);
  const std::vector<FunctionId> ids = point.function_ids(asked);
  Sensitivity s;
  s.design_variables = space.names();
  s.functions = function_names(ids);
  s.values = point.values(ids);
  Gradients g = point.gradients(ids, options.method, {options.fd_step, options.fd_tolerance});
  s.method = method_name(g.method);
  s.method_reason = std::move(g.method_reason);
  s.gradient = std::move(g.gradient);
  s.analyses = 1 + g.analyses;
  s.timing_s = point.take_timing();
  s.analysis = std::move(point).release_analysis();
  return s;
}

}  // namespace rotoropt::sensitivity
