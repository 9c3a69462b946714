// What the direct (multiblade_sensitivity.cpp) and adjoint (multiblade_adjoint.cpp) derivatives of
// the multiblade roots share (docs/sensitivity.md, "Multiblade roots"). Φ_MB = D 𝒯(T_p)⁻¹ Φ(T_p, 0) 𝒯(0)
// (MB-2) with 𝒯 and D design-independent, so for a root with right and left eigenvectors v, y of Φ_MB
// (yᵀv = 1)
//   dμ = yᵀ dΦ_MB v = ℓᵀ dΦ(T_p, 0) r,  ℓ = 𝒯(T_p)⁻ᵀ D y,  r = 𝒯(0) v,
// and dΦ is that of the discrete Magnus product (magnus_sensitivity.hpp): Σ_j a_jᵀ L_exp(Ω_j, dΩ_j) b_j
// per segment (the dense path: one over the 2nN_b + n_f states; the blockwise path: one per blade on
// its 2n states), dα = Re(dμ/μ)/T_p, dω = ±Im(dμ/μ)/T_p with the sign of the branch the root took.
// A(ψ) at each Magnus point is that of multiblade.cpp (interpolated samples of M, C, K and of the
// fixed-frame coupling, M_f, D̄_f): its derivative (state_derivative) and its adjoint onto the samples
// (add_state_adjoint) here; the samples' own derivatives come from the tangent passes
// (tangent_sensitivity.hpp, tangent_adjoint.hpp) and D_f's from the Pitt–Peters static term.
#pragma once

#include <Eigen/Core>
#include <Eigen/LU>
#include <complex>
#include <vector>

#include "rotoropt/sensitivity/floquet_core.hpp"
#include "rotoropt/stability/dynamic_inflow.hpp"
#include "rotoropt/stability/multiblade.hpp"

namespace rotoropt::sensitivity::multiblade {

// The derivative (or the adjoint weight) of what the multiblade stage reads at one sample azimuth.
// B_nu … F_nu empty without fixed-frame states.
struct SampleBlocks {
  Eigen::MatrixXd K, C, M, B_nu, F_p, F_v, F_a, F_nu;
};
SampleBlocks zero_blocks(int n, int nf);

// A run of Magnus steps [j0, j1) of `prop` over the period: A stored as A_ψ / scale (scale N_b in the
// scaled azimuth of multiblade.cpp, 1 for the blade-frame steps), Magnus points at
// ψ = psi0 + (j + c_g) h / scale; `dense` for the 2nN_b + n_f states (blade b at ψ + 2πb/N_b), else
// blade `blade`'s 2n states.
struct Segment {
  const stability::MagnusPropagation* prop = nullptr;
  int j0 = 0, j1 = 0;
  double scale = 1.0, psi0 = 0.0;
  bool dense = false;
  int blade = 0;
};

// The multiblade stage as the derivatives read it.
struct Stage {
  const stability::FloquetResult* blade = nullptr;
  const stability::FixedFrameStates* fixed = nullptr;  // null: none
  int nb = 0, n = 0, nf = 0;
  double period = 0.0;
  std::vector<Segment> segments;
  Eigen::PartialPivLU<Eigen::MatrixXd> mass_lu, mass_t;  // M_f and M_fᵀ
  Eigen::PartialPivLU<Eigen::MatrixXcd> vt_lu;           // of the right eigenvectors' transpose (left ones)
  Eigen::PartialPivLU<Eigen::MatrixXd> tp_t;             // 𝒯(T_p)ᵀ
  Eigen::MatrixXd t0;                                    // 𝒯(0)
};
// std::invalid_argument when `mb` is not the result of `blade` (and `fixed`).
Stage make_stage(const stability::FloquetResult& blade, const stability::MultibladeResult& mb,
                 const stability::FixedFrameStates* fixed, const char* who);

// One root: μ (the eigenvalue of its eigen_index), the sign of dω, the period, and per segment the
// forward and backward sweeps. ConvergenceError for a repeated (or nearly repeated) multiplier.
struct RootSweeps {
  std::complex<double> mu;
  double wsign = 1.0;
  std::vector<floquet::RootSweep> segments;
};
RootSweeps root_sweeps(const Stage& st, const stability::MultibladeResult& mb, int root, const char* who);

// The data of one blade at a Magnus point (segment step j, Gauss point g).
struct PointBlade {
  Eigen::VectorXd weights;                     // on the samples
  Eigen::PartialPivLU<Eigen::MatrixXd> M, Mt;  // M(ψ_b) and its transpose
  Eigen::MatrixXd AK, AC, AB, Fa;              // −M⁻¹K, −M⁻¹C, −M⁻¹B_ν, F_a at ψ_b
};
std::vector<PointBlade> point_blades(const Stage& st, const Segment& seg, int j, int g);

// dA_ψ at the point from the samples' derivatives (one variable) and dD̄_f.
Eigen::MatrixXd state_derivative(const Stage& st, const Segment& seg, const std::vector<PointBlade>& pts,
                                 const std::vector<SampleBlocks>& d, const Eigen::MatrixXd& dDf);
// Ā_ψ at the point pulled back onto the samples' weights w and D̄_f's (Dbar).
void add_state_adjoint(const Stage& st, const Segment& seg, const std::vector<PointBlade>& pts,
                       const Eigen::MatrixXd& Abar, std::vector<SampleBlocks>& w, Eigen::MatrixXd& Dbar);

// The base inflow at a sample (as stability::dynamic_inflow_stages): controls, first-harmonic inflow,
// ν(ψ), and ∂(Δλ, λₛ, λ_c)/∂(inflow unknowns) (3 × 8; empty without the unknowns).
struct InflowSample {
  Eigen::Matrix<double, response::kControls, 1> controls;
  Eigen::Vector2d inflow_1 = Eigen::Vector2d::Zero();
  Eigen::Vector3d nu = Eigen::Vector3d::Zero();
  Eigen::MatrixXd d;
  Eigen::Matrix<double, 3, 2> S = Eigen::Matrix<double, 3, 2>::Zero();  // c S(ψ) of (PP-5)
};
InflowSample inflow_sample(const stability::PerturbationModel& pm, const stability::InflowBase& base,
                           double psi);

// dμ/dα_s and dλ_f/dα_s of aero::hub_plane_mu and aero::free_stream_inflow.
Eigen::Vector2d flow_rates(const response::BladeModel& model, double alpha_s);

// D_f(ψ) = ∂(𝓛(ν)ν)/∂ν (PP-6) at (μ, λ_f, ν): its derivative along (dμ, dλ_f, dν), and the gradient of
// ⟨D̄, D_f⟩ with respect to (μ, λ_f, ν₀, ν₁, ν₂).
Eigen::Matrix3d static_jacobian_derivative(double mu, double lambda_f, const Eigen::Vector3d& nu, double dmu,
                                           double dlambda_f, const Eigen::Vector3d& dnu);
Eigen::Matrix<double, 5, 1> static_jacobian_gradient(double mu, double lambda_f, const Eigen::Vector3d& nu,
                                                     const Eigen::Matrix3d& Dbar);

}  // namespace rotoropt::sensitivity::multiblade
