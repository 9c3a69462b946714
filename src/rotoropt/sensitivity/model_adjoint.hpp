// The adjoint (reverse) counterparts of the direct method's per-variable derivatives
// (docs/sensitivity.md "Adjoint"). Where the direct method pushes one design variable forward through
// the stages (BladeModelSensitivity, BaseStateDerivative), the adjoint pulls one function back: its
// partial derivatives with respect to the design-dependent data of each stage, with the states held
// fixed. Every design variable then costs element-local work only:
//   df/dD_j = Σ_e f̄_sec[e] · ∂sec[e]/∂D_j   (sections: Eq. 16-21 through element_section<Jet>),
// once the modes' dependence has been folded into f̄_sec by the adjoint of the eigenproblem.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "rotoropt/response/modal_residual.hpp"
#include "rotoropt/section/section_properties.hpp"
#include "rotoropt/sensitivity/residual_sensitivity.hpp"

namespace rotoropt::sensitivity {

// ∂f/∂(blade model) for one scalar f at fixed states and controls: the sections of every element
// (the centrifugal tension's dependence on the masses already folded into their `mass` entries), and
// the modal basis (its point rows B and G, root and tip rows, frequencies), in the layout of
// response::ModalBasis. Sizes follow the model: sections per element, B per basis point (slots ×
// modes), G per point (modes × modes), the rows and ω per mode. Empty vectors/matrices mean zero.
struct BladeModelAdjoint {
  std::vector<section::SectionProperties<double>> sections;
  std::vector<Eigen::Matrix<double, response::kSlots, Eigen::Dynamic>> B;
  std::vector<Eigen::MatrixXd> G;
  Eigen::RowVectorXd root_dw, root_dv, tip_w, tip_v, tip_phi;
  Eigen::VectorXd omega;
};

// A zero adjoint sized for `model` (every entry present, all zero).
BladeModelAdjoint zero_model_adjoint(const response::BladeModel& model);

// a += scale * b (sizes as zero_model_adjoint; empty entries of b are skipped).
void accumulate(BladeModelAdjoint& a, const BladeModelAdjoint& b, double scale = 1.0);

// The directional derivative along variable c of `s`: Σ_e f̄_sec[e]·dsec + Σ_q ⟨B̄_q, dB_q⟩ + ⟨Ḡ_q, dG_q⟩
// + root, tip rows + ω̄·dω. The identity that every adjoint here is tested by (adjoint against direct).
double contract(const BladeModelAdjoint& a, const BladeModelSensitivity& s, int c);

}  // namespace rotoropt::sensitivity
