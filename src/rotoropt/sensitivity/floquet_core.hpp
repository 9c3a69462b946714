// What the direct (floquet_sensitivity.cpp) and adjoint (floquet_adjoint.cpp) Floquet-root derivatives
// share (Eq. 10-12, docs/sensitivity.md): the roots' multiplier sweeps and branch signs, the scaled
// adjoint Fréchet derivative of a Magnus step, and the tangent-block evaluation at a spanwise point.
//
// Tangent blocks. With the local inputs x (response::LocalInputs) seeded by their map S = ∂x/∂(δp, δṗ, δp̈)
// onto the n stability coordinates (columns R of the basis), one Jet pass of section_loads gives
// ∂(g, N_x)/∂(δp, δṗ, δp̈), and r = Σ w [Bᵀ g + (G p) N_x] gives [K C M] = Σ w [BRᵀ Jg + GpR JN] + N_x G_RR
// on the K block (Eq. 11). The 3n coordinates are taken in chunks of a Jet of L ∈ {6, 12, 18, 24}
// directions (chunk_plan), so that any number of stability modes (1 … 40) costs about the same per
// coordinate; the passes (floquet_pass.hpp) are instantiated once per size, one translation unit each.
#pragma once

#include <Eigen/Core>
#include <Eigen/LU>
#include <complex>
#include <numbers>
#include <string>
#include <vector>

#include "rotoropt/response/local_inputs.hpp"
#include "rotoropt/section/section_properties.hpp"
#include "rotoropt/sensitivity/magnus_sensitivity.hpp"
#include "rotoropt/stability/floquet.hpp"

namespace rotoropt::sensitivity::floquet {

inline constexpr double kTwoPi = 2.0 * std::numbers::pi;
inline constexpr int kSec = section::SectionProperties<double>::size;
inline constexpr int kControls = response::kControls;
inline constexpr int kSlots = response::kSlots;
inline constexpr int kLocal = response::kLocal;
inline constexpr int kOut = kSlots + 1;  // g (10) and the axial load

// std::invalid_argument unless `floquet` is the result of a pm.size()-mode perturbation model.
void check_floquet_result(const stability::PerturbationModel& pm, const stability::FloquetResult& floquet,
                          const char* who);

// The sign of dω in Im(dλ/λ)/T: ω = ±|arg λ| / T + k, k locally constant, takes the branch nearer ω.
double branch_sign(const stability::StabilityRoot& root);

// One root's forward and backward sweeps (multiplier_sweep), branch sign and multiplier.
struct RootSweep {
  MultiplierSweep sweep;
  double wsign = 1.0;
  std::complex<double> multiplier;
};
RootSweep root_sweep(const stability::PerturbationModel& pm, const stability::FloquetResult& floquet,
                     const stability::StabilityRoot& root, const char* who);

// Z_r = L_exp(Ωᵀ, a bᵀ) of step j for each root r (a, b: its backward and forward sweeps), so that
// ⟨Z_r, dΩ⟩ = a_jᵀ L_exp(Ω_j, dΩ_j) b_j: one batched Fréchet derivative (ExpFrechetPade of Ωᵀ) for the
// real and imaginary parts of every root.
std::vector<Eigen::MatrixXcd> step_frechet_adjoint(const Eigen::MatrixXd& Omega,
                                                   const std::vector<const RootSweep*>& roots, std::size_t j);

// The Magnus points of a Floquet result (two per step, 2j + g): azimuth, interpolation weights on the
// samples (stability/periodic_interpolation.hpp), the interpolated M's transposed factorization, and A.
struct MagnusPoint {
  double psi = 0.0;
  Eigen::VectorXd weights;
  Eigen::PartialPivLU<Eigen::MatrixXd> lu_Mt;
  const Eigen::MatrixXd* A = nullptr;
};
std::vector<MagnusPoint> magnus_points(const stability::FloquetResult& floquet);

// The adjoint of the sampled, interpolated Magnus propagation (Eq. 10-11): given Ω̄_j per step (the
// weight of ⟨Ω̄_j, dΩ_j⟩), per Magnus point Ā_1 = h/2 Ω̄ + κh² (A₂ᵀΩ̄ − Ω̄A₂ᵀ), Ā_2 = h/2 Ω̄ + κh² (Ω̄A₁ᵀ −
// A₁ᵀΩ̄), κ = √3/12; Y_K, Y_C = −M⁻ᵀ Ā (lower blocks); W = [Y_K, Y_C, Y_K A_Kᵀ + Y_C A_Cᵀ] (n × 3n), so
// that ⟨Ā, dA⟩ = ⟨W, [dK dC dM]⟩; and W_i = Σ_g S_N(ψ_g − ψ_i) W_g onto the samples. Scalar: double or
// std::complex<double> (bilinear products, no conjugation). Adds to `samples` (N entries, n × 3n each).
template <class Scalar>
using MatrixX = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;
template <class Scalar>
void add_sample_adjoint(const stability::FloquetResult& floquet, const std::vector<MagnusPoint>& points,
                        std::size_t step, const MatrixX<Scalar>& Omega_bar,
                        std::vector<MatrixX<Scalar>>& samples);

// The chunks [c0, c0 + len) of the 3n stability coordinates and the Jet size L of their passes.
struct Chunk {
  int c0 = 0, len = 0;
};
struct ChunkPlan {
  int jet = 18;  // L
  std::vector<Chunk> chunks;
};
ChunkPlan chunk_plan(int coordinates);

// A spanwise point's base state (response::PointBase) and its map onto the stability coordinates.
struct StabilityPoint {
  response::PointBase base;
  Eigen::Matrix<double, kSlots, Eigen::Dynamic> BR;  // B's stability columns
  Eigen::VectorXd GpR, GpdR, GpddR;                  // G p, G ṗ, G p̈ there
  Eigen::MatrixXd GRR;                               // G's stability rows and columns
  response::StateMap S;                              // kLocal × 3n
};
void make_stability_point(const response::BladeModel& model, const std::vector<double>& T_outer,
                          const std::vector<int>& R, std::size_t q, const Eigen::VectorXd& p,
                          const Eigen::VectorXd& pd, const Eigen::VectorXd& pdd, StabilityPoint& sp);

// A design direction at a point (Eq. 8): the local inputs' change dx, the change dS of their map
// (from dB_R and dG p, dG ṗ, dG p̈ there), the section's change (zero off the variable's element), the
// tension's and the controls'.
struct PointDirection {
  response::LocalVector dx;
  Eigen::VectorXd dGpR, dGpdR, dGpddR;
  response::StateMap dS;
  section::SectionProperties<double> dsection;
  bool own = false;  // the section moves (the variable's element is the point's)
  double dtension = 0.0;
  Eigen::Matrix<double, kControls, 1> dcontrols;
  Eigen::Vector2d dinflow_1 = Eigen::Vector2d::Zero();  // (dλₛ, dλ_c), with PassInput::inflow
};

// What a tangent pass reads: the point, its section, the controls, ψ, and the directions.
struct PassInput {
  const response::BladeModel* model = nullptr;
  const StabilityPoint* point = nullptr;
  const Eigen::Matrix<double, kControls, 1>* controls = nullptr;
  double psi = 0.0;
  const std::vector<PointDirection>* directions = nullptr;
  // With the Pitt–Peters inflow states (stability/dynamic_inflow.hpp): the first-harmonic inflow
  // (λₛ, λ_c) of the base state as two more controls, three more coordinates 3n … 3n + 2 seeding
  // (λ, λₛ, λ_c) (S and dS carry zero columns there), and the disk loads (D of modal_residual.hpp's
  // InflowTangent) as two more outputs. The model's inflow must be pitt_peters.
  bool inflow = false;
  Eigen::Vector2d inflow_1 = Eigen::Vector2d::Zero();
};

// The coordinates of a pass: 3n, and 3 more with inflow.
inline int pass_coordinates(const PassInput& in) {
  return 3 * static_cast<int>(in.point->BR.cols()) + (in.inflow ? 3 : 0);
}

// With inflow: the model with pitt_peters inflow (as stability::dynamic_inflow_stages), and a state map
// padded with the inflow coordinates' zero columns up to `coords` (the passes read every column).
inline response::BladeModel pitt_peters_model(const response::BladeModel& m) {
  response::BladeModel out = m;
  out.aero.inflow = input::InflowModel::pitt_peters;
  return out;
}
inline void pad_inflow_columns(response::StateMap& S, int coords) {
  const int c0 = static_cast<int>(S.cols());
  S.conservativeResize(Eigen::NoChange, coords);
  S.rightCols(coords - c0).setZero();
}

// The direct pass's outputs on the 3n coordinates (columns), per direction.
struct TangentJacobian {
  Eigen::Matrix<double, kSlots, Eigen::Dynamic> Jg;  // ∂g/∂(δp, δṗ, δp̈)
  Eigen::RowVectorXd JN;                             // ∂N_x/∂(...)
  double N = 0.0;
  // Their design derivatives, direction c in the columns [3n c, 3n (c + 1)) (one wide block, so that
  // the contraction onto [K C M] is one product for all directions).
  Eigen::Matrix<double, kSlots, Eigen::Dynamic> dJg;
  Eigen::RowVectorXd dJN;
  std::vector<double> dN;
  // With inflow: the disk loads' Jet parts (2 × coordinates) and their design derivatives.
  Eigen::Matrix<double, 2, Eigen::Dynamic> Jd, dJd;
};
// The chunk [c0, c0 + len) (len ≤ L) for the directions [v0, v0 + count) (count ≤ K).
template <int L, int K>
void tangent_pass(const PassInput& in, Chunk chunk, int v0, int count, TangentJacobian& out);

// The adjoint pass: its outer directions are unit changes of the inputs (local inputs, section
// properties, tension, controls); per output k of (g, N_x): H[k] = ∂²out_k/∂(δ…)∂(inputs) (3n × kIn).
inline constexpr int kSecAt = kLocal;
inline constexpr int kTenAt = kSecAt + kSec;
inline constexpr int kCtlAt = kTenAt + 1;
inline constexpr int kIn = kCtlAt + kControls;
struct TangentSecondOrder {
  Eigen::Matrix<double, kSlots, Eigen::Dynamic> Jg;
  Eigen::RowVectorXd JN;
  double N = 0.0;
  Eigen::Matrix<double, kOut, kLocal> Jx;                     // ∂(g, N_x)/∂x
  std::vector<Eigen::Matrix<double, Eigen::Dynamic, kIn>> H;  // kOut entries
  Eigen::Matrix<double, 1, kIn> dN;                           // ∂N_x/∂(inputs)
};
template <int L>
void second_order_pass(const PassInput& in, Chunk chunk, TangentSecondOrder& out);

// The adjoint pass by reverse mode over the Jet (core/jet_tape.hpp): for weight sets f, U_f (kOut × 3n)
// on the outputs' Jet parts and c_f on N_x, the gradient of Φ_f = Σ_{k,c} U_f[k,c] ∂out_k/∂δ_c + c_f N_x
// over the kIn inputs (xb_f = c_f ∂N/∂in + Σ_k U_f[k,:] H[k] of the forward-over-forward pass) and over
// the seeds, S̄_f = ∂Φ_f/∂S = J_xᵀ U_f (kLocal × 3n); and the Jet parts Jg, JN, N as the passes above.
struct TangentReverse {
  Eigen::Matrix<double, kSlots, Eigen::Dynamic> Jg;
  Eigen::RowVectorXd JN;
  double N = 0.0;
  std::vector<Eigen::Matrix<double, 1, kIn>> xb;                  // per weight set
  std::vector<Eigen::Matrix<double, kLocal, Eigen::Dynamic>> Sb;  // per weight set
  Eigen::Matrix<double, 2, Eigen::Dynamic> Jd;                    // with inflow: the disk loads' Jet parts
  std::vector<Eigen::Vector2d> xb_inflow;  // with inflow: ∂Φ_f/∂(λₛ, λ_c) (U_f then has kOut + 2 rows)
};
template <int L>
void reverse_pass(const PassInput& in, Chunk chunk, bool first, const std::vector<Eigen::MatrixXd>& U,
                  const std::vector<double>& c, TangentReverse& out);

// All chunks of the plan (dispatch on L): the direct pass for the directions in batches of at most
// 30 (rounded up to 4, 8, 16 or 30), the adjoint pass forward over forward (the reference of the
// reverse pass's test) and by reverse mode (what the adjoint runs).
void tangent_jacobian(const ChunkPlan& plan, const PassInput& in, int directions, TangentJacobian& out);
void tangent_second_order(const ChunkPlan& plan, const PassInput& in, TangentSecondOrder& out);
void tangent_reverse(const ChunkPlan& plan, const PassInput& in, const std::vector<Eigen::MatrixXd>& U,
                     const std::vector<double>& c, TangentReverse& out);

}  // namespace rotoropt::sensitivity::floquet
