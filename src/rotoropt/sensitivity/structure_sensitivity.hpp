// Structure-stage design sensitivities (docs/model.md §8): the derivatives of the structural matrices,
// the rotating frequencies (Eq. 7), the mode shapes and the autorotational inertia (Eq. 6) with
// respect to every design variable D_j. The matrix derivatives come from the Jet instantiation of
// the section and element routines (exact, including the box-beam chain of Eq. 20-21).
//
// Eq. (7), mass-normalised modes (φᵀMφ = 1): ∂ω_i²/∂D = φ_iᵀ (∂K/∂D − ω_i² ∂M/∂D) φ_i.
// Mode shapes: the rotating_modes eigen-solution is complete (all free DOFs), so the expansion
//   ∂φ_i/∂D = Σ_{k≠i} φ_k φ_kᵀ(∂K − ω_i² ∂M)φ_i / (ω_i² − ω_k²) − ½ (φ_iᵀ ∂M φ_i) φ_i
// is exact (not a truncated modal approximation) for distinct frequencies; it keeps φᵀMφ = 1.
// Only Φᵀ ∂K Φ and Φᵀ ∂M Φ enter, and they are formed element by element (the element's own matrices
// and, through its mass, the tension of the elements inboard): no global matrix per variable.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "rotoropt/section/design.hpp"
#include "rotoropt/structure/blade_structure.hpp"
#include "rotoropt/structure/modes.hpp"

namespace rotoropt::sensitivity {

struct StructureSensitivity {
  Eigen::MatrixXd domega2;                 // modes × design variables: ∂ω_i²/∂D_j (Eq. 7)
  Eigen::MatrixXd dfrequency;              // ∂ω_i/∂D_j, per rev
  std::vector<int> shape_modes;            // the modes whose shape derivatives are given
  std::vector<Eigen::MatrixXd> dshapes;    // per design variable: free DOFs × shape_modes.size()
  Eigen::RowVectorXd dautorotation_ratio;  // ∂(I/I_b)/∂D_j, I_b of the baseline design fixed
};

// Sensitivities of `structure` (the analysis of `design`), shape derivatives for `shape_modes`
// (indices into structure.modes). `baseline_inertia` is I_b of Eq. (6). `variables` (indices into D;
// empty: all) limits the work to those columns: the others are left zero (dshapes empty). Throws
// std::runtime_error if a requested shape's frequency is repeated (its derivative is then not unique).
StructureSensitivity structure_sensitivity(const structure::BladeMesh& mesh,
                                           const section::SectionModel& model, const Eigen::VectorXd& design,
                                           const structure::StructureResult& structure,
                                           double baseline_inertia, const std::vector<int>& shape_modes,
                                           const std::vector<int>& variables = {});

}  // namespace rotoropt::sensitivity
