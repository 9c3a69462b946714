// What the direct and the adjoint methods share of the trim equations' design dependence (Eq. 8): the
// trim unknowns' controls and ∂(trim equations)/∂(hub mean loads, flapping) at the solution.
#pragma once

#include <Eigen/Core>
#include <string>

#include "rotoropt/pipeline/analysis.hpp"

namespace rotoropt::sensitivity {

// Which blade control (θ0, θ1c, θ1s, λ, α_s) a trim unknown drives (−1: the lateral tilt drives none).
int control_of(const std::string& trim_unknown);

// ∂(trim equations)/∂y, y = (hub mean F (3), M (3); β1c, β1s): the equations hold the design only
// through y (nt × 8; nt = 0 for a case without trim unknowns).
Eigen::MatrixXd trim_equation_rows(const pipeline::Problem& problem, const pipeline::Analysis& a);

}  // namespace rotoropt::sensitivity
