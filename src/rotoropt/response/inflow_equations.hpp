// Dynamic inflow in the periodic response (docs/model.md §4, "Dynamic inflow in the response"): the
// Pitt–Peters states (aero/pitt_peters.hpp) as unknowns of the coupled Newton system, their mean and
// N_b/rev harmonics (the rotor's forcing of identical blades has no other harmonics):
//   ν(ψ) = ν̄ + ν^c cos N_bψ + ν^s sin N_bψ,   ν̄₀ = λ − λ_f (λ the trim's mean inflow),
// with the 8 unknowns after the trim's, x = (ν̄ₛ, ν̄_c, ν₀^c, ν₀^s, νₛ^c, νₛ^s, ν_c^c, ν_c^s). The blade
// sees λ(ψ) = λ + ν₀^c cos N_bψ + ν₀^s sin N_bψ and λₛ(ψ), λ_c(ψ) (blade_section.hpp). Equations: the
// Galerkin projections of (PP-2) on 1, cos N_bψ, sin N_bψ,
//   E = ⟨φ, M ν̇ + 𝓛(ν)ν − F⟩ / (2 V̄_T),   F(ψ) = c Σ_m S(ψ_m) D(ψ_m),  ⟨φ, F⟩ = c N_b ⟨φ, S D⟩ (DI-1)
// (D the blade's disk loads, S(ψ) = [[1, 0], [0, sin ψ], [0, cos ψ]], ⟨1, f⟩ = mean, ⟨cos, f⟩ = (1/π)∫ f
// cos N_bψ), scaled by 2V̄_T = 2√(μ² + λ²) to the units of the momentum equation it generalizes. The
// mean ν₀ row replaces the trim's inflow equation; the other 8 follow the trim rows.
#pragma once

#include <Eigen/Core>

#include "rotoropt/response/modal_residual.hpp"
#include "rotoropt/response/periodic_response.hpp"

namespace rotoropt::response {

inline constexpr int kInflowUnknowns = 8;
using InflowVector = Eigen::Matrix<double, kInflowUnknowns, 1>;

// The blade's inflow inputs at ψ: Δλ (added to the trim's λ), λₛ, λ_c; and their derivatives in x.
struct InflowAt {
  Eigen::Vector3d value;
  Eigen::Matrix<double, 3, kInflowUnknowns> d;  // rows Δλ, λₛ, λ_c
};
InflowAt inflow_inputs(const InflowVector& x, int blades, double psi);

// The blade's controls and first-harmonic inflow at ψ of a converged response (its trim, and with
// dynamic inflow its inflow unknowns): the inputs of evaluate_blade there.
struct BladeInputs {
  Eigen::Matrix<double, kControls, 1> controls;
  Eigen::Vector2d inflow_1 = Eigen::Vector2d::Zero();
};
BladeInputs blade_inputs_at(const PeriodicResponse& r, int blades, double psi);

// ∂E/∂D of one time point (weight w in ψ) of the response's quadrature: E's 9 rows (InflowEquations::
// finish's order) per unit change of the blade's disk loads D there, at the trim's mean λ and α_s. The
// design enters the inflow equations only through D (DI-1): the direct and adjoint sensitivities use it.
Eigen::Matrix<double, 9, 2> inflow_disk_rows(const BladeModel& model, double lambda, double alpha_s, double w,
                                             double psi);

// Accumulates the time-quadrature of (DI-1) over the points of the response, then gives the 9
// equations with their Jacobian on the unknowns z = (nodes, trim, inflow) of the coupled system.
class InflowEquations {
 public:
  // `trim_columns` the trim unknowns' columns' controls map (kControls × nt, as coupled_system's),
  // `trim_lambda`, `trim_alpha` the columns of λ and α_s among them (−1: not unknowns).
  InflowEquations(const BladeModel& model, const InflowVector& x, double lambda, double alpha_s, int nodes,
                  const Eigen::MatrixXd& dcontrols, int trim_lambda, int trim_alpha, bool with_jacobian);
  // One time point of element j (weight w in ψ, Lagrange H, dH, ddH in ψ): the blade evaluated with
  // inflow_inputs(x, ψ); `node_column[a]` the first column of local node a.
  void add_point(double w, double psi, const BladeEvaluation& ev, const std::vector<int>& node_column,
                 const Eigen::VectorXd& H, const Eigen::VectorXd& dH, const Eigen::VectorXd& ddH);
  // E (9) and ∂E/∂z (9 × columns): rows (ν̄₀, ν̄ₛ, ν̄_c, ν₀^c, ν₀^s, νₛ^c, νₛ^s, ν_c^c, ν_c^s).
  void finish(Eigen::Matrix<double, 9, 1>& E, Eigen::MatrixXd& dE) const;

 private:
  const BladeModel& model_;
  InflowVector x_;
  double lambda_, alpha_s_, c_;
  int nodes_, nt_, trim_lambda_, trim_alpha_;
  Eigen::MatrixXd dctl_;
  bool jac_;
  Eigen::Matrix<double, 9, 1> forcing_ = Eigen::Matrix<double, 9, 1>::Zero();  // ⟨φ, F⟩
  Eigen::MatrixXd dforcing_;                                                   // 9 × columns
  // ⟨φ, 𝓛(ν)ν⟩ with its derivative in (λ, α_s, x): 9 × 10.
  Eigen::Matrix<double, 9, 1> static_ = Eigen::Matrix<double, 9, 1>::Zero();
  Eigen::Matrix<double, 9, 10> dstatic_ = Eigen::Matrix<double, 9, 10>::Zero();
};

}  // namespace rotoropt::response
