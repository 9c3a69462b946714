// A function of the analysis as a typed id, parsed once from its stable name (sensitivity.hpp):
//   objective                      the objective J (Eq. 22)
//   Fx4 Fy4 Fz4 Mx4 My4 Mz4        a 4/rev hub-load amplitude (component 0..5)
//   theta0 theta1c theta1s shaft_tilt   a trim variable, degrees (component 0..3)
//   autorotation                   I/I_b (Eq. 6)
//   omega_<label>                  a rotating frequency of a response mode, per rev
//   alpha_<label>                  a Floquet root's real part (damping), per rev
//   omega_stab_<label>             a Floquet root's frequency, per rev
// In multiblade coordinates (an analysis whose multiblade stage has fixed-frame states, or a name with
// a type; docs/sensitivity.md, "Multiblade roots"):
//   alpha_<label>_<type>[n]        one multiblade root: type collective, progressive, regressive or
//                                  differential, n the harmonic (named for N_b ≥ 5, as the sweep's columns)
//   alpha_<label>                  the least damped of the mode's multiblade roots (the largest α)
//   alpha_<state>                  a fixed-frame state's root (lambda0, lambdas, lambdac)
// The names are the interface of the CLI, the JSON outputs, the optimizer's recorder, the report and the
// Python module; the ids are what the sensitivity code works with.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "rotoropt/pipeline/analysis.hpp"

namespace rotoropt::sensitivity {

enum class FunctionKind { objective, hub_load, trim, autorotation, frequency, root_damping, root_frequency };

struct FunctionId {
  FunctionKind kind = FunctionKind::objective;
  int component = 0;            // hub_load: Fx..Mz (0..5); trim: theta0, theta1c, theta1s, shaft_tilt (0..3);
                                // a multiblade root: its harmonic (0: the first)
  std::string label;            // frequency and Floquet roots: the mode label (1L, 2F, ...)
  std::string multiblade = {};  // a multiblade root's type; empty: none named
  bool operator==(const FunctionId&) const = default;
};

// The id of a stable name, or nothing for a name that is not one.
std::optional<FunctionId> parse_function(const std::string& name);
// The ids of `names`; std::invalid_argument naming the first that is not a function's name.
std::vector<FunctionId> parse_functions(const std::vector<std::string>& names);
// The stable name of an id (parse_function's inverse).
std::string function_name(const FunctionId& id);
std::vector<std::string> function_names(const std::vector<FunctionId>& ids);

// The trim unknown's name of a trim id ("theta0", "theta1c", "theta1s", "shaft_tilt"), as in
// PeriodicResponse::trim_unknowns.
const std::string& trim_name(int component);

// Floquet roots: need the stability stage.
inline bool is_root(const FunctionId& id) {
  return id.kind == FunctionKind::root_damping || id.kind == FunctionKind::root_frequency;
}
bool any_root(const std::vector<FunctionId>& ids);
// The hub-load functions (objective and the six components): explicit functions of the response.
inline bool is_hub(const FunctionId& id) {
  return id.kind == FunctionKind::objective || id.kind == FunctionKind::hub_load;
}
// The functions of the structure alone (frequencies, autorotation): no response state.
inline bool is_structural(const FunctionId& id) {
  return id.kind == FunctionKind::frequency || id.kind == FunctionKind::autorotation;
}
// Whether a root function of `a` is a multiblade root (multiblade_root): its name has a type, or the
// analysis' multiblade stage has fixed-frame states (dynamic inflow; its blade-frame roots then lack
// the inflow states and are not what the functions mean).
bool is_multiblade_root(const pipeline::Analysis& a, const FunctionId& id);
// The multiblade root a root function names: the typed root, the least damped root of the mode, or the
// fixed state's; nullptr when the analysis has none.
const stability::MultibladeRoot* multiblade_root(const pipeline::Analysis& a, const FunctionId& id);

// The distinct Floquet-root labels of `ids`, in order of first appearance.
std::vector<std::string> root_labels(const std::vector<FunctionId>& ids);

// The value of `id` at an analysis with the response (std::invalid_argument otherwise); nothing if the
// analysis lacks it (a mode not in the response basis, a root not identified or not computed).
std::optional<double> value_of(const pipeline::Analysis& a, const FunctionId& id);

}  // namespace rotoropt::sensitivity
