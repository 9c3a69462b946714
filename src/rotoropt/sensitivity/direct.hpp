// The paper's direct analytical sensitivities (docs/sensitivity.md): response and trim by one
// back-substitution per variable with the solution's factorized tangent (Eq. 8), hub loads and
// objective by differentiating the force summation (Eq. 9), Floquet roots by Eq. 10-12 through the
// Magnus steps (floquet_sensitivity.hpp), frequencies by Eq. 7/14, autorotation by Eq. 15, the box
// beam through Eq. 20-21 (element_section<Jet>).
#pragma once

#include <Eigen/Core>
#include <string>
#include <utility>
#include <vector>

#include "rotoropt/pipeline/analysis.hpp"
#include "rotoropt/sensitivity/function_id.hpp"

namespace rotoropt::sensitivity {

// d(functions)/dD_j for the design indices `variables` (into D), at the analysis `a` of `problem`
// (run with keep_tangent; with stability if any requested function is a Floquet root). Rows follow
// `functions`. Stage timings are appended to `timing_s`.
Eigen::MatrixXd direct_gradient(const pipeline::Problem& problem, const pipeline::Analysis& a,
                                const std::vector<int>& variables, const std::vector<FunctionId>& functions,
                                std::vector<std::pair<std::string, double>>& timing_s);
// The same by name (parse_functions; std::invalid_argument for an unknown one).
Eigen::MatrixXd direct_gradient(const pipeline::Problem& problem, const pipeline::Analysis& a,
                                const std::vector<int>& variables, const std::vector<std::string>& functions,
                                std::vector<std::pair<std::string, double>>& timing_s);

}  // namespace rotoropt::sensitivity
