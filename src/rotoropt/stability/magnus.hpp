// Fourth-order Magnus propagation of x' = A(ψ) x over one revolution (docs/model.md, "Stability"):
// per step j of length h = 2π / N, with A₁, A₂ at the two Gauss points ψ_j + c₁,₂ h, c₁,₂ = ½ ∓ √3/6,
//   Ω_j = h/2 (A₁ + A₂) + (√3/12) h² (A₂ A₁ − A₁ A₂),  E_j = exp(Ω_j),  Φ = E_N ⋯ E_1.
// Every step is kept: the transition matrix's derivative (sensitivity/magnus_sensitivity.hpp, Eq.
// 10-12) is that of exactly this discrete Φ.
#pragma once

#include <Eigen/Core>
#include <array>
#include <functional>
#include <vector>

namespace rotoropt::stability {

// One Magnus step and what its derivative needs.
struct MagnusStep {
  Eigen::MatrixXd A1, A2;  // A at ψ_j + c₁h and ψ_j + c₂h
  Eigen::MatrixXd Omega;   // Ω_j
  Eigen::MatrixXd E;       // exp(Ω_j)
};

struct MagnusPropagation {
  double h = 0.0;
  std::vector<MagnusStep> steps;
  Eigen::MatrixXd transition;  // Φ = E_N ⋯ E_1
};

// The two Gauss abscissae of a step, as fractions of h.
std::array<double, 2> magnus_gauss_points();

// Ω of one step from A at its two Gauss points.
Eigen::MatrixXd magnus_exponent(const Eigen::MatrixXd& A1, const Eigen::MatrixXd& A2, double h);

// Φ(2π, 0) with `steps` Magnus steps, keeping every step. std::invalid_argument for steps < 1;
// ConvergenceError (with the azimuth) for a non-finite Ω (e.g. a singular M(ψ)) or an overflowing Φ.
MagnusPropagation magnus_propagate(const std::function<Eigen::MatrixXd(double)>& state_matrix, int steps);

}  // namespace rotoropt::stability
