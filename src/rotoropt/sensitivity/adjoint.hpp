// Adjoint design sensitivities (docs/sensitivity.md "Adjoint"): one transposed solve with the
// solution's factorized tangent per function, Kₜᵀ λ = ∂f/∂z (Eq. 8 transposed), then
//   df/dD = ∂f/∂D − λᵀ ∂R/∂D,
// with ∂f/∂D and λᵀ ∂R/∂D gathered as partial derivatives with respect to the blade model
// (BladeModelAdjoint: sections, modal basis) by the reverse of the residual and of the force summation
// (residual_adjoint), the Floquet roots by one backward Magnus sweep per root (floquet_adjoint.hpp)
// whose base-state dependence joins ∂f/∂z, and the modes' dependence on the design by the adjoint of
// the eigenproblem (structure_adjoint.hpp). Per design variable only element-local work remains.
#pragma once

#include <Eigen/Core>
#include <string>
#include <utility>
#include <vector>

#include "rotoropt/pipeline/analysis.hpp"
#include "rotoropt/sensitivity/function_id.hpp"
#include "rotoropt/sensitivity/model_adjoint.hpp"

namespace rotoropt::sensitivity {

// As direct_gradient (direct.hpp): rows follow `functions`, columns `variables` (indices into D).
Eigen::MatrixXd adjoint_gradient(const pipeline::Problem& problem, const pipeline::Analysis& a,
                                 const std::vector<int>& variables, const std::vector<FunctionId>& functions,
                                 std::vector<std::pair<std::string, double>>& timing_s);
Eigen::MatrixXd adjoint_gradient(const pipeline::Problem& problem, const pipeline::Analysis& a,
                                 const std::vector<int>& variables, const std::vector<std::string>& functions,
                                 std::vector<std::pair<std::string, double>>& timing_s);

namespace detail {
// The response stage's part: per function, ∂f/∂(response blade model) of the total derivative at fixed
// modes and sections' design (explicit part minus λᵀ ∂R/∂model), for the hub-load and trim functions
// (zero for the others). Exposed for the tests (contract against the direct method).
std::vector<BladeModelAdjoint> response_model_adjoints(const pipeline::Problem& problem,
                                                       const pipeline::Analysis& a,
                                                       const std::vector<std::string>& functions);
}  // namespace detail

}  // namespace rotoropt::sensitivity
