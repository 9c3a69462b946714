#include "rotoropt/sensitivity/functions.hpp"

#include <fmt/format.h>

#include <numbers>
#include <stdexcept>

#include "rotoropt/response/modal_residual.hpp"

namespace rotoropt::sensitivity {

namespace {

constexpr double kDegrees = 180.0 / std::numbers::pi;
const char* const kLoads[6] = {"Fx4", "Fy4", "Fz4", "Mx4", "My4", "Mz4"};

void require_response(const pipeline::Analysis& a) {
  if (!a.blade || !a.response || !a.hub)
    throw std::invalid_argument("sensitivity functions: the analysis has no periodic response and hub loads");
}

// Names in the order of function_values, the roots labelled `roots`.
std::vector<std::string> names_with(const pipeline::Analysis& a, const std::vector<std::string>& roots) {
  std::vector<std::string> out = {"objective"};
  for (const char* l : kLoads) out.emplace_back(l);
  for (const char* t : {"theta0", "theta1c", "theta1s", "shaft_tilt", "autorotation"}) out.emplace_back(t);
  for (const std::string& l : a.blade->basis.labels) out.push_back("omega_" + l);
  for (const std::string& l : roots) {
    out.push_back("alpha_" + l);
    out.push_back("omega_stab_" + l);
  }
  return out;
}

std::vector<std::string> root_labels(const pipeline::Analysis& a) {
  std::vector<std::string> out;
  for (const stability::StabilityRoot& r : a.stability->roots) out.push_back(r.label);
  return out;
}

}  // namespace

FunctionTable function_values(const pipeline::Analysis& a) {
  require_response(a);
  FunctionTable t;
  t.names = names_with(a, a.stability ? root_labels(a) : std::vector<std::string>{});
  t.values.resize(static_cast<Eigen::Index>(t.names.size()));
  Eigen::Index k = 0;
  const hubloads::HubLoads& h = *a.hub;
  const response::TrimVariables& trim = a.response->trim;
  t.values[k++] = h.objective;
  for (int j = 0; j < 6; ++j) t.values[k++] = h.amplitude_Nb[j];
  for (double v : {trim.theta0, trim.theta1c, trim.theta1s, trim.alpha_s}) t.values[k++] = v * kDegrees;
  t.values[k++] = a.autorotation_ratio;
  for (int j = 0; j < a.blade->basis.modes; ++j) t.values[k++] = a.blade->basis.omega[j];
  if (a.stability)
    for (const stability::StabilityRoot& r : a.stability->roots) {
      t.values[k++] = r.real;
      t.values[k++] = r.imag;
    }
  return t;
}

std::vector<std::string> function_names(const pipeline::Analysis& a, bool with_stability) {
  require_response(a);
  if (with_stability && !a.stability)
    throw std::invalid_argument("sensitivity functions: the analysis did not run the stability stage");
  return names_with(a, with_stability ? root_labels(a) : std::vector<std::string>{});
}

std::vector<std::string> function_names(const pipeline::Problem& problem, const pipeline::Analysis& a,
                                        bool with_stability) {
  require_response(a);
  if (!with_stability || a.stability) return function_names(a, with_stability);
  using structure::Motion;
  std::vector<std::string> roots;
  for (int k : response::select_modes(a.structure.modes, problem.input.analysis.stability_modes,
                                      {Motion::lag, Motion::flap, Motion::torsion}))
    roots.push_back(a.structure.modes.info[k].label);
  return names_with(a, roots);
}

bool is_stability_function(const std::string& name) {
  return name.starts_with("alpha_") || name.starts_with("omega_stab_");
}

}  // namespace rotoropt::sensitivity
