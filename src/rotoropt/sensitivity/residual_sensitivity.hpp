// Explicit design derivative of the blade's modal residual, the right-hand side ∂r/∂D of Eq. (8):
// the modal states (p, ṗ, p̈), the controls and ψ held fixed, the blade model rebuilt at D + dD.
// The design acts on r = Σ_gp w [Bᵀ g + (G p) N_x] + root springs and damper + 2 ζ ω ṗ
// (modal_residual.hpp) through
//   - the section properties of its own element (element_section<Jet>, Eq. 16-21 for the box beam),
//     at that element's Gauss points only;
//   - the centrifugal tension T(x) = ∫_x^L m (e + ξ cβ) cβ dξ, at the points inboard of the element;
//   - the modal basis: Φ(D) (the exact modal expansion of structure_sensitivity.hpp) moves B, G, the
//     root rows of the articulated springs and damper, the tip rows, and ω in the modal damping.
// Split in two: `blade_model_sensitivity` does the per-design work (mode-shape derivatives and the
// basis derivatives, O(variables)); `residual_sensitivity` is then evaluated at any (p, ṗ, p̈, ψ): one
// Jet pass per Gauss point on the local inputs (independent of the number of variables) and a few small
// products per variable.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "rotoropt/response/modal_residual.hpp"
#include "rotoropt/section/design.hpp"
#include "rotoropt/sensitivity/structure_sensitivity.hpp"
#include "rotoropt/structure/blade_structure.hpp"
#include "rotoropt/structure/modes.hpp"

namespace rotoropt::sensitivity {

// The design derivative of a BladeModel, per selected design variable.
struct BladeModelSensitivity {
  std::vector<int> variables;                                // indices j into D
  std::vector<int> element;                                  // element of each variable
  std::vector<section::SectionProperties<double>> dsection;  // ∂(sections[element])/∂D_j
  std::vector<response::ModalBasisDerivative> basis;         // ∂(basis)/∂D_j
  // The same basis derivatives side by side per spanwise point, for batched products:
  // [dB_1 | … | dB_nv] (slots × modes·nv), and stacked [dB_1; …; dB_nv] (slots·nv × modes) and
  // [dG_1; …; dG_nv] (modes·nv × modes), so that dB_j p for all j is one product.
  std::vector<Eigen::MatrixXd> dB_all, dB_stack, dG_stack;
};

// `structure` is the analysis of `design`, `model` the blade model built from it (make_blade_model).
// `variables` empty means all. Throws std::invalid_argument on an index out of range or a design
// whose size is not six per element.
BladeModelSensitivity blade_model_sensitivity(const structure::BladeMesh& mesh,
                                              const section::SectionModel& sections,
                                              const Eigen::VectorXd& design,
                                              const structure::StructureResult& structure,
                                              const response::BladeModel& model,
                                              std::vector<int> variables = {});
// The same with the structure-stage sensitivities already computed for all variables of D; their
// shape_modes must include the basis modes (model.basis.index), in any order.
BladeModelSensitivity blade_model_sensitivity(const structure::BladeMesh& mesh,
                                              const section::SectionModel& sections,
                                              const Eigen::VectorXd& design,
                                              const structure::StructureResult& structure,
                                              const StructureSensitivity& structure_sens,
                                              const response::BladeModel& model, std::vector<int> variables);

struct ResidualSensitivity {
  Eigen::MatrixXd dr;     // modes × variables: ∂r/∂D_j
  Eigen::MatrixXd droot;  // 6 × variables: ∂root/∂D_j (root loads of evaluate_blade)
  // With dynamic inflow, 2 × variables: ∂D/∂D_j of the disk loads D = (∫f_z, ∫R_x f_z) of
  // evaluate_blade; empty otherwise.
  Eigen::MatrixXd ddisk;
};

// ∂r/∂D_j and ∂root/∂D_j at the given states, controls (radians, as evaluate_blade), ψ and (dynamic
// inflow) first-harmonic inflow λₛ, λ_c.
ResidualSensitivity residual_sensitivity(const response::BladeModel& model, const BladeModelSensitivity& s,
                                         const Eigen::VectorXd& p, const Eigen::VectorXd& pd,
                                         const Eigen::VectorXd& pdd,
                                         const Eigen::Matrix<double, response::kControls, 1>& controls,
                                         double psi,
                                         const Eigen::Vector2d& inflow_1 = Eigen::Vector2d::Zero());

// The total derivative of the root loads along each variable: its explicit design change (as
// `residual_sensitivity`'s droot) plus the state change dP, dṖ, dP̈ (modes × variables) and the
// control change (kControls × variables), from one Jet pass per spanwise point. Equals droot +
// root_p dP + root_v dṖ + root_a dP̈ + root_c dcontrols of evaluate_blade, at a fraction of the cost
// (the force summation of the hub loads, Eq. 9, calls it at every azimuth).
Eigen::MatrixXd root_load_derivative(const response::BladeModel& model, const BladeModelSensitivity& s,
                                     const Eigen::VectorXd& p, const Eigen::VectorXd& pd,
                                     const Eigen::VectorXd& pdd, const Eigen::MatrixXd& dP,
                                     const Eigen::MatrixXd& dPd, const Eigen::MatrixXd& dPdd,
                                     const Eigen::Matrix<double, response::kControls, 1>& controls,
                                     const Eigen::MatrixXd& dcontrols, double psi,
                                     const Eigen::Vector2d& inflow_1 = Eigen::Vector2d::Zero(),
                                     const Eigen::MatrixXd& dinflow_1 = Eigen::MatrixXd());
// (dinflow_1: with dynamic inflow the change of λₛ, λ_c, 2 × variables; empty: none.)

// The adjoint of (r, root loads) at one point (p, ṗ, p̈, controls, ψ), for several functions at once:
// given weights μ (modes × functions) on the modal residual r and ρ (6 × functions) on the root loads,
// adds ∂(μ_fᵀ r + ρ_fᵀ root)/∂(blade model) to adjoints[f] (BladeModelAdjoint, model_adjoint.hpp: the
// sections with the tension folded into the masses, B, G, the root rows, ω), and returns the same
// scalars' derivatives with respect to the states and controls. One Jet pass per spanwise point, as
// residual_sensitivity, and no work per design variable: the reverse of residual_sensitivity and
// root_load_derivative.
struct StateAdjoint {
  Eigen::MatrixXd p, pd, pdd;  // modes × functions
  Eigen::MatrixXd controls;    // kControls × functions
  Eigen::MatrixXd inflow_1;    // 2 × functions: λₛ, λ_c (dynamic inflow; zero otherwise)
};
struct BladeModelAdjoint;
StateAdjoint residual_adjoint(const response::BladeModel& model, const Eigen::VectorXd& p,
                              const Eigen::VectorXd& pd, const Eigen::VectorXd& pdd,
                              const Eigen::Matrix<double, response::kControls, 1>& controls, double psi,
                              const Eigen::MatrixXd& mu, const Eigen::MatrixXd& rho,
                              std::vector<BladeModelAdjoint>& adjoints,
                              const Eigen::Vector2d& inflow_1 = Eigen::Vector2d::Zero(),
                              const Eigen::MatrixXd& disk = Eigen::MatrixXd());
// (With dynamic inflow, `inflow_1` the blade's λₛ, λ_c and `disk` (2 × functions, empty: none)
// weights on its disk loads D = (∫f_z, ∫R_x f_z), the forcing of the inflow equations.)

// d(tip row)/dD_j of the tip flap deflection w(L) = tip_w p, as modes × variables (column j is
// d(tip_w)ᵀ/dD_j); the wind-tunnel trim's flapping equations use it.
Eigen::MatrixXd tip_w_sensitivity(const BladeModelSensitivity& s);

}  // namespace rotoropt::sensitivity
