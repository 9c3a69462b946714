// Adjoint sensitivities of the multiblade Floquet roots (docs/sensitivity.md, "Multiblade roots"):
// per requested root, the partial derivatives of α and ω with respect to the blade model, the base
// harmonics, the controls and (with the Pitt–Peters inflow states) the response's 8 inflow unknowns,
// for all design variables at once. Per Magnus step of the multiblade period
// Z_j = L_exp(Ω_jᵀ, a_j b_jᵀ) with the sweeps of ℓ, r (multiblade_core.hpp), Ω̄ = Re, ±Im of Z/μ over
// T_p; its adjoint through the Magnus exponent and A(ψ) onto the samples of M, C, K and the coupling
// (multiblade_core.hpp), then through the samples' tangent passes (tangent_adjoint.hpp) and D_f's
// static term. The cost does not depend on the number of design variables.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "rotoropt/response/modal_residual.hpp"
#include "rotoropt/sensitivity/model_adjoint.hpp"
#include "rotoropt/stability/dynamic_inflow.hpp"
#include "rotoropt/stability/multiblade.hpp"

namespace rotoropt::sensitivity {

struct MultibladeRootAdjoint {
  std::string label, multiblade;
  int harmonic = 0;
  BladeModelAdjoint model_real, model_imag;        // as RootAdjoint
  Eigen::MatrixXd harmonics_real, harmonics_imag;  // as RootAdjoint
  Eigen::Matrix<double, response::kControls, 1> controls_real, controls_imag;
  Eigen::VectorXd inflow_real, inflow_imag;  // 8 (empty without inflow states)
};

// For each root index into mb.roots: dα = contract(model_real, s, c) + ⟨harmonics_real, dharmonics⟩ +
// controls_real · dcontrols + inflow_real · dinflow (the same for ω), the arguments as
// multiblade_root_sensitivity. std::invalid_argument as there.
std::vector<MultibladeRootAdjoint> multiblade_root_adjoint(const stability::PerturbationModel& pm,
                                                           const stability::FloquetResult& blade,
                                                           const stability::MultibladeResult& mb,
                                                           const stability::InflowBase* base,
                                                           const stability::StabilitySettings& settings,
                                                           const std::vector<int>& roots);

}  // namespace rotoropt::sensitivity
