// Rotating free vibration, Eq. (5): (K − ω² M) φ = 0 about the undeformed blade (docs/model.md §2).
#pragma once

#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

#include "rotoropt/structure/blade_structure.hpp"

namespace rotoropt::structure {

struct ModeInfo {
  std::string label;  // "1L", "1F", "1T", "1A", ...: family and order within the family
  Motion motion = Motion::flap;
  int order = 0;
  double per_rev = 0.0;  // ω/Ω ≥ 0; 0 for a rigid-body mode (ω² within round-off of 0)
  std::array<double, 4> energy_fraction{};  // kinetic-energy share in lag, flap, torsion, axial DOFs
};

struct RotatingModes {
  Eigen::VectorXd omega2;  // ascending
  Eigen::MatrixXd shapes;  // free DOFs × modes, mass-normalised: Φᵀ M Φ = I, Φᵀ K Φ = diag(ω²)
  std::vector<ModeInfo> info;
  int find(const std::string& label) const;  // index of the mode with this label, or -1
};

char motion_letter(Motion m);

// All modes of the free-DOF system, labelled by a one-to-one match (largest total mass-weighted
// overlap, Hungarian assignment) with the uncoupled lag, flap, torsion and axial modes; the order
// within a family then follows ascending frequency. Throws ConvergenceError (exit 3) naming the stage
// and the quantity on non-finite matrices or eigen-solutions, and on ω² < 0 (static divergence).
RotatingModes rotating_modes(const BladeMesh& mesh, const StructuralMatrices<double>& sm);

}  // namespace rotoropt::structure

namespace rotoropt::structure {

// The structure stage as one function: matrices, modes and autorotational inertia for a design.
struct StructureResult {
  StructuralMatrices<double> matrices;
  RotatingModes modes;
  double autorotation_inertia = 0.0;  // ∫ m r² dx / (m0 R³)
};
StructureResult analyze_structure(const BladeMesh& mesh,
                                  const std::vector<section::SectionProperties<double>>& sec);

}  // namespace rotoropt::structure
