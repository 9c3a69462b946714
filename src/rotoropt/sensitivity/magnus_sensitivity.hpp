// Derivatives of the Floquet transition matrix and its roots (Eq. 10-12), for the sensitivity stage.
//
// The stability stage integrates x' = A(ψ) x over one revolution by the fourth-order Magnus method
// (stability/magnus.hpp, which computes and keeps the steps): per step j of length h, with A₁, A₂ at the two
// Gauss points,
//   Ω_j = h/2 (A₁ + A₂) + (√3/12) h² (A₂ A₁ − A₁ A₂),  E_j = exp(Ω_j),  Φ = E_N ⋯ E_1.
// The derivative of that discrete Φ, not of the exact one, is what these routines give:
//   dΩ_j = h/2 (dA₁ + dA₂) + (√3/12) h² (dA₂ A₁ + A₂ dA₁ − dA₁ A₂ − A₁ dA₂),
//   dE_j = L_exp(Ω_j, dΩ_j), the Fréchet derivative of the exponential, from the block identity
//          exp([Ω E; 0 Ω]) = [exp Ω  L_exp(Ω, E); 0  exp Ω]   (Higham, Functions of Matrices, Thm 3.6),
//   dλ_k = y_kᵀ dΦ x_k = Σ_j a_jᵀ dE_j b_j   (Eq. 10, y_kᵀ x_k = 1),
// with b_j = E_{j−1} ⋯ E_1 x_k propagated forward and a_j = (E_N ⋯ E_{j+1})ᵀ y_k backward, so a
// multiplier's derivative needs no product of matrices per design variable.
// Eq. (12) with its misprint corrected (docs/model.md): dα/dD = (1/T) (λ^R dλ^R + λ^I dλ^I) / |λ|².
#pragma once

#include <Eigen/Core>
#include <Eigen/LU>
#include <array>
#include <complex>
#include <vector>

#include "rotoropt/stability/magnus.hpp"

namespace rotoropt::sensitivity {

// dΩ of one step from A and dA at its two Gauss points.
Eigen::MatrixXd magnus_exponent_derivative(const Eigen::MatrixXd& A1, const Eigen::MatrixXd& A2,
                                           const Eigen::MatrixXd& dA1, const Eigen::MatrixXd& dA2, double h);

// exp(Ω) and the Fréchet derivative L_exp(Ω, E) together.
struct ExpFrechet {
  Eigen::MatrixXd exp, frechet;
};
ExpFrechet exp_frechet(const Eigen::MatrixXd& Omega, const Eigen::MatrixXd& direction);

// exp(Ω) and L_exp(Ω, E) for many E by scaling and squaring with the Padé approximant and its Fréchet
// derivative (Al-Mohy & Higham 2009, Algorithm 6.4; degree and scaling s from ‖Ω‖₁ as Eigen's exp).
// The constructor does what depends on Ω alone (s, the even powers, U, V, the LU of V − U, the squares
// R_i); each frechet() costs the products M₂ₖ, L_U, L_V, one solve and the recurrence L ← R L + L R.
// The block form exp_frechet is its reference (same result to round-off).
class ExpFrechetPade {
 public:
  explicit ExpFrechetPade(const Eigen::MatrixXd& Omega);
  const Eigen::MatrixXd& exp() const { return R_.back(); }
  int degree() const { return degree_; }
  int squarings() const { return static_cast<int>(R_.size()) - 1; }
  // L = L_exp(Ω, E) (L must not alias E; the workspace makes this not const).
  void frechet(const Eigen::MatrixXd& E, Eigen::MatrixXd& L);
  Eigen::MatrixXd frechet(const Eigen::MatrixXd& E) {
    Eigen::MatrixXd L;
    frechet(E, L);
    return L;
  }

 private:
  int degree_ = 13;
  double scale_ = 1.0;                       // 2^−s
  Eigen::MatrixXd A_;                        // 2^−s Ω
  std::vector<Eigen::MatrixXd> pow_;         // A², A⁴, … (A⁸ with degree 9)
  Eigen::MatrixXd W_, W1_, Z1_;              // U = A W; with degree 13 also W₁, Z₁ of Algorithm 6.4
  Eigen::PartialPivLU<Eigen::MatrixXd> lu_;  // of V − U
  std::vector<Eigen::MatrixXd> R_;           // R_0 = r_m(A), R_{i+1} = R_i², R_s = exp(Ω)
  std::vector<Eigen::MatrixXd> M_;           // workspace: M₂, M₄, …
  Eigen::MatrixXd E_, Lw_, Lu_, Lv_, T_;     // workspace
};

// L_exp(Ω, E_i) for each direction, sharing the per-Ω work (ExpFrechetPade).
std::vector<Eigen::MatrixXd> exp_frechet_many(const Eigen::MatrixXd& Omega,
                                              const std::vector<Eigen::MatrixXd>& directions);

// dΦ for the given dA at every step's two Gauss points (dA[j] = {dA₁, dA₂}).
Eigen::MatrixXd transition_derivative(const stability::MagnusPropagation& prop,
                                      const std::vector<std::array<Eigen::MatrixXd, 2>>& dA);

// The forward and backward propagated eigenvectors of a multiplier: b_j and a_j of the header.
struct MultiplierSweep {
  std::vector<Eigen::VectorXcd> forward, backward;  // b_j, a_j for j = 0 … N−1
};
MultiplierSweep multiplier_sweep(const stability::MagnusPropagation& prop, const Eigen::VectorXcd& right,
                                 const Eigen::VectorXcd& left);

// dλ = Σ_j a_jᵀ L_exp(Ω_j, dΩ_j) b_j for one direction (dA per step as in transition_derivative).
std::complex<double> multiplier_derivative(const stability::MagnusPropagation& prop,
                                           const MultiplierSweep& sweep,
                                           const std::vector<std::array<Eigen::MatrixXd, 2>>& dA);

// Eq. (12), corrected: dα = (1/T) Re(conj(λ) dλ) / |λ|², T = 2π.
double root_real_part_derivative(std::complex<double> multiplier, std::complex<double> dmultiplier);

// dA of A = [0 I; −M⁻¹K −M⁻¹C] from dM, dC, dK: the lower blocks are −M⁻¹(dK + dM A_K) and
// −M⁻¹(dC + dM A_C), with A_K = −M⁻¹K and A_C = −M⁻¹C the lower blocks of A.
Eigen::MatrixXd state_matrix_derivative(const Eigen::MatrixXd& M, const Eigen::MatrixXd& A,
                                        const Eigen::MatrixXd& dM, const Eigen::MatrixXd& dC,
                                        const Eigen::MatrixXd& dK);

}  // namespace rotoropt::sensitivity
