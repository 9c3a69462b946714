// The functions the sensitivity stage and the optimizer work on, read from a converged analysis, under
// stable names (sensitivity.hpp): objective, Fx4 … Mz4, alpha_<label>, omega_stab_<label>,
// omega_<label>, autorotation, theta0, theta1c, theta1s, shaft_tilt.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "rotoropt/pipeline/analysis.hpp"

namespace rotoropt::sensitivity {

struct FunctionTable {
  std::vector<std::string> names;
  Eigen::VectorXd values;
};

// Every function the analysis has, in a fixed order: objective, the six 4/rev loads, the trim
// (degrees), autorotation, omega_<label> for the response modes (basis order), then alpha_ and
// omega_stab_ for each identified Floquet root (root order) when the analysis ran the stability stage.
FunctionTable function_values(const pipeline::Analysis& a);

// The names function_values would give for analyses of this problem (without running one), with or
// without the Floquet roots. Used to check --functions before any analysis.
std::vector<std::string> function_names(const pipeline::Analysis& a, bool with_stability);

// True for names of Floquet-root functions (alpha_*, omega_stab_*).
bool is_stability_function(const std::string& name);

}  // namespace rotoropt::sensitivity
