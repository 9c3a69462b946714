// Adjoint of the structure stage (docs/sensitivity.md "Adjoint"): df/dD_j for every design
// variable from one reverse pass per scalar function f, at element-local cost per variable.
//
// Eigenproblem adjoint per seeded mode i (λ = ω², per rev; mass-normalised φ; dK, dM the symmetric
// parts of the matrix derivatives, as the direct method, structure_sensitivity.hpp):
//   dφ_i = Σ_{k≠i} φ_k φ_kᵀ(dK − λ_i dM)φ_i/(λ_i − λ_k) − ½(φ_iᵀdMφ_i)φ_i,   dλ_i = φ_iᵀ(dK − λ_i dM)φ_i (Eq.
//   7)
// and dω_i = dλ_i/(2ω_i), so that for the seed's w_i = ∂f/∂φ_i and ω̄_i = ∂f/∂ω_i
//   w_iᵀdφ_i + ω̄_i dω_i = a_iᵀ(dK − λ_i dM)φ_i − ½(w_iᵀφ_i) φ_iᵀdMφ_i                     (A1)
//   ψ_i = Σ_{k≠i} φ_k (φ_kᵀw_i)/(λ_i − λ_k),   a_i = ψ_i + ω̄_i/(2ω_i) φ_i                   (A2)
// i.e. Σ_i (A1) = ⟨dK, X_K⟩ + ⟨dM, X_M⟩ with                                                 (A3)
//   X_K = sym Σ_i a_i φ_iᵀ,   X_M = sym Σ_i (−λ_i a_i − ½(w_iᵀφ_i)φ_i) φ_iᵀ.
// The complete eigen-solution of structure.modes makes (A2) exact, as the direct expansion.
// Assembly (Eq. 5) is a sum of element matrices, so (A3) = Σ_e ⟨dK_e, X_K,e⟩ + ⟨dM_e, X_M,e⟩ on the
// element's free DOFs: one Jet pass per element over its 10 section properties and the tension it
// carries gives f̄_sec[e] and T̄_e. The tension of element e is Σ_{e'>e} ΔT_{e'}(m_{e'}), so
// f̄_mass[e'] += (∂ΔT_{e'}/∂m) Σ_{e<e'} T̄_e (reverse accumulation of the tension bars);
// Eq. (6): f̄_mass[e] += Ā/I_b ∫_e r² dx. Finally df/dD_j = f̄_sec[e_j] · ∂sec[e_j]/∂D_j (Eq. 16-21).
#pragma once

#include <Eigen/Core>
#include <vector>

#include "rotoropt/response/modal_residual.hpp"
#include "rotoropt/section/design.hpp"
#include "rotoropt/sensitivity/model_adjoint.hpp"
#include "rotoropt/structure/blade_structure.hpp"
#include "rotoropt/structure/modes.hpp"

namespace rotoropt::sensitivity {

struct StructureAdjointSeed {                                // one scalar function f
  std::vector<section::SectionProperties<double>> sections;  // ∂f/∂sections[e] at fixed modes (empty: zero)
  std::vector<int> modes;                                    // indices into structure.modes
  Eigen::MatrixXd dshapes;  // free DOFs × modes.size(): ∂f/∂φ_i (mass-normalised φ of structure.modes)
  Eigen::VectorXd domega;   // ∂f/∂ω_i per rev (modes.size()), may be empty
  double dautorotation = 0.0;  // ∂f/∂(I/I_b), I_b = baseline_inertia
};

// BladeModelAdjoint → seed: sections copied, modes = model.basis.index, dshapes = the basis adjoint
// (response::modal_basis_adjoint), domega = a.omega.
StructureAdjointSeed structure_seed(const structure::BladeMesh& mesh,
                                    const structure::StructureResult& structure,
                                    const response::BladeModel& model, const BladeModelAdjoint& a);

// df/dD_j for every seed (rows) and variable (columns: `variables`, indices into D; empty = all).
// Throws std::runtime_error if a seeded mode's frequency is repeated, std::invalid_argument on sizes.
Eigen::MatrixXd structure_adjoint_gradient(const structure::BladeMesh& mesh,
                                           const section::SectionModel& model, const Eigen::VectorXd& design,
                                           const structure::StructureResult& structure,
                                           double baseline_inertia,
                                           const std::vector<StructureAdjointSeed>& seeds,
                                           const std::vector<int>& variables = {});

}  // namespace rotoropt::sensitivity
