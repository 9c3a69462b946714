// Adjoint sensitivities of the Floquet roots (Eq. 10-12): per requested root, the partial
// derivatives of α and ω with respect to everything the perturbation equations depend on, for all
// design variables at once. Per Magnus step j (magnus_sensitivity.hpp):
//   dλ/λ = Σ_j ⟨Z_j / λ, dΩ_j⟩,  Z_j = L_exp(Ω_jᵀ, a_j b_jᵀ)            (Eq. 10, adjoint form)
//   dα = Re(dλ/λ) / T,  dω = ±Im(dλ/λ) / T                              (Eq. 12 corrected, branch sign)
// then the adjoints of magnus_exponent_derivative (weights on A₁, A₂) and state_matrix_derivative
// (weights W_K, W_C, W_M on the tangent blocks at each Gauss point), and the gradient of
// Σ_q w ⟨W, tangent_q⟩ with respect to the local inputs by one forward-over-forward pass per spanwise
// point (MultiDual over the stability-coordinate Jet, its 41 directions the local inputs), chained to
// the basis rows B_q, G_q, the sections (tension folded into the masses), the base harmonics and the
// controls. The cost does not depend on the number of design variables; all roots share the passes.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "rotoropt/response/modal_residual.hpp"
#include "rotoropt/sensitivity/model_adjoint.hpp"
#include "rotoropt/stability/floquet.hpp"

namespace rotoropt::sensitivity {

struct RootAdjoint {
  std::string label;
  // ∂α/∂, ∂ω/∂ (per rev) of pm.model(): sections (tension folded into the masses), B_q, G_q, root
  // rows (articulated springs, lag damper), ω (modal damping).
  BladeModelAdjoint model_real, model_imag;
  // ∂/∂ base harmonic content: pm.response_modes() × pm.harmonics().cols().
  Eigen::MatrixXd harmonics_real, harmonics_imag;
  // ∂/∂ controls (radians).
  Eigen::Matrix<double, response::kControls, 1> controls_real, controls_imag;
};

// For each label, dα = contract(model_real, s, c) + ⟨harmonics_real, dharmonics⟩ + controls_real ·
// dcontrols for every variable c of a blade-model sensitivity s of pm.model() (the same for ω).
// Any number of stability modes (floquet_core.hpp). std::invalid_argument on an unknown label.
std::vector<RootAdjoint> floquet_root_adjoint(const stability::PerturbationModel& pm,
                                              const stability::FloquetResult& floquet,
                                              const std::vector<std::string>& labels);

}  // namespace rotoropt::sensitivity
