// The functions the sensitivity stage and the optimizer work on, read from a converged analysis, under
// stable names (function_id.hpp): objective, Fx4 … Mz4, alpha_<label>, omega_stab_<label>,
// omega_<label>, autorotation, theta0, theta1c, theta1s, shaft_tilt.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "rotoropt/pipeline/analysis.hpp"
#include "rotoropt/sensitivity/function_id.hpp"

namespace rotoropt::sensitivity {

struct FunctionTable {
  std::vector<std::string> names;
  Eigen::VectorXd values;
};

// Every function the analysis has, in a fixed order: objective, the six 4/rev loads, the trim
// (degrees), autorotation, omega_<label> for the response modes (basis order), then alpha_ and
// omega_stab_ for each identified Floquet root (root order: alpha_1L, omega_stab_1L, alpha_1F, ...) when
// the analysis ran the stability stage. std::invalid_argument for an analysis without the response.
FunctionTable function_values(const pipeline::Analysis& a);

// The ids of function_values's functions, in its order, with or without the Floquet roots
// (with_stability needs an analysis that ran the stability stage: std::invalid_argument otherwise).
std::vector<FunctionId> function_ids(const pipeline::Analysis& a, bool with_stability);
// As above, and with_stability for an analysis that did not run the stability stage: the root labels
// are then those the stage would identify (stability::stability_mode_selection of the case).
std::vector<FunctionId> function_ids(const pipeline::Problem& problem, const pipeline::Analysis& a,
                                     bool with_stability);

// The names of function_ids (used to check --functions).
std::vector<std::string> function_names(const pipeline::Analysis& a, bool with_stability);
std::vector<std::string> function_names(const pipeline::Problem& problem, const pipeline::Analysis& a,
                                        bool with_stability);

// True for names of Floquet-root functions (alpha_*, omega_stab_*, also at a condition: alpha_2L@hover).
bool is_stability_function(const std::string& name);

// The roots of an analysis by the names after "alpha_": the blade frame's labels, or, when its
// multiblade stage has fixed-frame states (dynamic inflow), every multiblade root ("1L_collective",
// "1L_regressive", …, "lambda0"), named as the sweep's columns.
std::vector<std::string> root_names(const pipeline::Analysis& a);
// The roots a stability constraint on the mode `label` holds: the blade-frame root, or in multiblade
// coordinates with fixed-frame states every multiblade root of that mode. Empty: the analysis has none.
std::vector<std::string> constrained_roots(const pipeline::Analysis& a, const std::string& label);

}  // namespace rotoropt::sensitivity
