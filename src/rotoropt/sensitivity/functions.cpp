#include "rotoropt/sensitivity/functions.hpp"

#include <stdexcept>

namespace rotoropt::sensitivity {

namespace {

void require_response(const pipeline::Analysis& a) {
  if (!a.blade || !a.response || !a.hub)
    throw std::invalid_argument("sensitivity functions: the analysis has no periodic response and hub loads");
}

// Ids in the order of function_values, the roots labelled `roots`.
std::vector<FunctionId> ids_with(const pipeline::Analysis& a, const std::vector<std::string>& roots) {
  using K = FunctionKind;
  std::vector<FunctionId> out = {{K::objective, 0, {}}};
  for (int i = 0; i < 6; ++i) out.push_back({K::hub_load, i, {}});
  for (int i = 0; i < 4; ++i) out.push_back({K::trim, i, {}});
  out.push_back({K::autorotation, 0, {}});
  for (const std::string& l : a.blade->basis.labels) out.push_back({K::frequency, 0, l});
  for (const std::string& l : roots) {  // a label, or a multiblade root's "<label>_<type>[n]"
    out.push_back(*parse_function("alpha_" + l));
    out.push_back(*parse_function("omega_stab_" + l));
  }
  return out;
}

// The roots of the analysis: the blade frame's, or with fixed-frame states (dynamic inflow) every
// multiblade root (named as the sweep's columns).
std::vector<std::string> identified_roots(const pipeline::Analysis& a) {  // root_names
  std::vector<std::string> out;
  if (a.multiblade && !a.multiblade->fixed_labels.empty()) {
    for (const stability::MultibladeRoot& r : a.multiblade->roots)
      out.push_back(stability::multiblade_root_name(r.label, r.multiblade, r.harmonic, a.multiblade->blades));
    return out;
  }
  if (a.stability)
    for (const stability::StabilityRoot& r : a.stability->roots) out.push_back(r.label);
  return out;
}

}  // namespace

FunctionTable function_values(const pipeline::Analysis& a) {
  require_response(a);
  const std::vector<FunctionId> ids = ids_with(a, identified_roots(a));
  FunctionTable t;
  t.names = function_names(ids);
  t.values.resize(static_cast<Eigen::Index>(ids.size()));
  for (std::size_t k = 0; k < ids.size(); ++k) t.values[static_cast<Eigen::Index>(k)] = *value_of(a, ids[k]);
  return t;
}

std::vector<FunctionId> function_ids(const pipeline::Analysis& a, bool with_stability) {
  require_response(a);
  if (with_stability && !a.stability)
    throw std::invalid_argument("sensitivity functions: the analysis did not run the stability stage");
  return ids_with(a, with_stability ? identified_roots(a) : std::vector<std::string>{});
}

std::vector<FunctionId> function_ids(const pipeline::Problem& problem, const pipeline::Analysis& a,
                                     bool with_stability) {
  require_response(a);
  if (!with_stability || a.stability) return function_ids(a, with_stability);
  std::vector<std::string> roots;
  for (int k : stability::stability_mode_selection(a.structure.modes, problem.input.analysis.stability_modes))
    roots.push_back(a.structure.modes.info[k].label);
  return ids_with(a, roots);
}

std::vector<std::string> function_names(const pipeline::Analysis& a, bool with_stability) {
  return function_names(function_ids(a, with_stability));
}

std::vector<std::string> function_names(const pipeline::Problem& problem, const pipeline::Analysis& a,
                                        bool with_stability) {
  return function_names(function_ids(problem, a, with_stability));
}

bool is_stability_function(const std::string& name) {
  const std::optional<FunctionId> id = parse_function(name.substr(0, name.rfind('@')));  // "<f>@<condition>"
  return id && is_root(*id);
}

std::vector<std::string> root_names(const pipeline::Analysis& a) {
  return identified_roots(a);
}

std::vector<std::string> constrained_roots(const pipeline::Analysis& a, const std::string& label) {
  std::vector<std::string> out;
  if (a.multiblade && !a.multiblade->fixed_labels.empty()) {
    for (const std::string& n : identified_roots(a))
      if (const std::optional<FunctionId> id = parse_function("alpha_" + n); id && id->label == label)
        out.push_back(n);
    return out;
  }
  if (a.stability && a.stability->find(label)) out.push_back(label);
  return out;
}

}  // namespace rotoropt::sensitivity
