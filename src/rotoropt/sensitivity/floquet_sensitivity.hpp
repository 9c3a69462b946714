// Direct sensitivities of the Floquet roots (Eq. 10-12, docs/sensitivity.md). The stability stage's
// A(ψ) = [0 I; −M⁻¹K −M⁻¹C] depends on the design through
//   - the base state: the response's harmonic content and the trim controls (they move with D, Eq. 8),
//   - the section properties of each variable's element and the centrifugal tension,
//   - the modal basis of the perturbation model (response modes and extra stability modes; the modes
//     move with D).
// dM, dC, dK at each Magnus Gauss point are the directional derivatives of the exact tangent of the
// modal residual (second derivatives of the section loads: a Jet seeded with the stability coordinates
// δp, δṗ, δp̈ gives M, C, K directly, a MultiDual over it the derivatives along a batch of design
// variables with one value part); dA by state_matrix_derivative, dλ as multiplier_derivative through
// the same Magnus steps and exponentials (magnus_sensitivity.hpp; per step either L_exp(Ω_j, dΩ_j)
// once per variable, shared by the roots, or, with more variables than twice the roots, the adjoint
// L_exp(Ω_jᵀ, a_j b_jᵀ) once per root), dα by Eq. (12) corrected, dω = ±Im(dλ/λ) / T with the sign of
// the branch ω = ±|arg λ| / T + k the root took (k is locally constant). Any number
// of stability modes: the tangent passes take the stability coordinates in chunks (floquet_core.hpp).
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "rotoropt/response/modal_residual.hpp"
#include "rotoropt/sensitivity/residual_sensitivity.hpp"
#include "rotoropt/stability/floquet.hpp"

namespace rotoropt::sensitivity {

// The change of the perturbation equations' base state along one design variable.
struct BaseStateDerivative {
  Eigen::MatrixXd dharmonics;  // response modes × harmonic columns, as PeriodicResponse::harmonics
  Eigen::Matrix<double, response::kControls, 1> dcontrols =
      Eigen::Matrix<double, response::kControls, 1>::Zero();
  // With dynamic inflow: the change of the response's 8 inflow unknowns (PeriodicResponse::inflow,
  // response/inflow_equations.hpp); empty: none.
  Eigen::VectorXd dinflow;
};

struct RootSensitivity {
  std::string label;
  Eigen::RowVectorXd dreal;  // dα/dD_j, per rev
  Eigen::RowVectorXd dimag;  // dω/dD_j, per rev
};

// M, C, K of the stability-mode blocks at ψ (as PerturbationModel::at) and, per variable of `s`,
// their directional derivatives dM, dC, dK along the design variable and its base-state change.
struct PerturbationMatricesSensitivity {
  stability::PerturbationMatrices value;
  std::vector<stability::PerturbationMatrices> d;
};
// An empty dharmonics means no change of the harmonic content. std::invalid_argument on mismatched sizes.
PerturbationMatricesSensitivity perturbation_matrices_sensitivity(
    const stability::PerturbationModel& pm, const BladeModelSensitivity& s,
    const std::vector<BaseStateDerivative>& dbase, double psi);

// One entry per root of `floquet` (same order), columns per variable of `s`. `s` must be the
// blade-model sensitivity of pm.model() (its basis: response modes then extra stability modes) for the
// same variables as `dbase` (one entry each). std::invalid_argument on mismatched sizes.
std::vector<RootSensitivity> floquet_root_sensitivity(const stability::PerturbationModel& pm,
                                                      const stability::FloquetResult& floquet,
                                                      const BladeModelSensitivity& s,
                                                      const std::vector<BaseStateDerivative>& dbase);

}  // namespace rotoropt::sensitivity
