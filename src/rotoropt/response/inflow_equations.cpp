#include "rotoropt/response/inflow_equations.hpp"

#include <cmath>
#include <numbers>

#include "rotoropt/aero/pitt_peters.hpp"
#include "rotoropt/core/jet.hpp"

namespace rotoropt::response {

namespace {
constexpr double kPi = std::numbers::pi;
constexpr int kNu = 2;  // directions of the static term's Jet: λ, α_s, then x (8)

// φ_k(ψ) of the projections: 1/(2π), cos N_bψ / π, sin N_bψ / π.
Eigen::Vector3d projection_weights(int blades, double psi) {
  return Eigen::Vector3d(0.5 / kPi, std::cos(blades * psi) / kPi, std::sin(blades * psi) / kPi);
}
}  // namespace

InflowAt inflow_inputs(const InflowVector& x, int blades, double psi) {
  const double c = std::cos(blades * psi), s = std::sin(blades * psi);
  InflowAt out;
  out.value = Eigen::Vector3d(x[2] * c + x[3] * s, x[0] + x[4] * c + x[5] * s, x[1] + x[6] * c + x[7] * s);
  out.d.setZero();
  out.d(0, 2) = c, out.d(0, 3) = s;
  out.d(1, 0) = 1.0, out.d(1, 4) = c, out.d(1, 5) = s;
  out.d(2, 1) = 1.0, out.d(2, 6) = c, out.d(2, 7) = s;
  return out;
}

BladeInputs blade_inputs_at(const PeriodicResponse& r, int blades, double psi) {
  BladeInputs b;
  b.controls = r.trim.controls();
  if (r.inflow.size() == kInflowUnknowns) {
    const InflowAt in = inflow_inputs(InflowVector(r.inflow), blades, psi);
    b.controls[3] += in.value[0];
    b.inflow_1 = in.value.tail<2>();
  }
  return b;
}

Eigen::Matrix<double, 9, 2> inflow_disk_rows(const BladeModel& model, double lambda, double alpha_s, double w,
                                             double psi) {
  const int nb = model.blades;
  const double c = aero::pitt_peters::coefficient_per_force(model.aero.solidity, model.aero.lock_number,
                                                            model.aero.cl_alpha, nb);
  const double mu = aero::hub_plane_mu(model.aero, alpha_s);
  const double scale = 1.0 / (2.0 * std::sqrt(mu * mu + lambda * lambda));
  const Eigen::Vector3d phi = projection_weights(nb, psi);
  Eigen::Matrix<double, 3, 2> S = Eigen::Matrix<double, 3, 2>::Zero();
  S(0, 0) = 1.0, S(1, 1) = std::sin(psi), S(2, 1) = std::cos(psi);
  Eigen::Matrix<double, 9, 2> raw;  // −∂⟨φ_k, F_i⟩/∂D, rows (k harmonic, i state)
  for (int k = 0; k < 3; ++k) raw.middleRows<3>(3 * k) = -(w * phi[k] * c * nb) * S;
  const int order[9] = {0, 1, 2, 3, 6, 4, 7, 5, 8};  // as finish
  Eigen::Matrix<double, 9, 2> out;
  for (int r = 0; r < 9; ++r) out.row(r) = scale * raw.row(order[r]);
  return out;
}

InflowEquations::InflowEquations(const BladeModel& model, const InflowVector& x, double lambda,
                                 double alpha_s, int nodes, const Eigen::MatrixXd& dcontrols, int trim_lambda,
                                 int trim_alpha, bool with_jacobian)
    : model_(model),
      x_(x),
      lambda_(lambda),
      alpha_s_(alpha_s),
      c_(aero::pitt_peters::coefficient_per_force(model.aero.solidity, model.aero.lock_number,
                                                  model.aero.cl_alpha, model.blades)),
      nodes_(nodes),
      nt_(static_cast<int>(dcontrols.cols())),
      trim_lambda_(trim_lambda),
      trim_alpha_(trim_alpha),
      dctl_(dcontrols),
      jac_(with_jacobian) {
  if (jac_) dforcing_ = Eigen::MatrixXd::Zero(9, nodes_ + nt_ + kInflowUnknowns);
}

void InflowEquations::add_point(double w, double psi, const BladeEvaluation& ev,
                                const std::vector<int>& node_column, const Eigen::VectorXd& H,
                                const Eigen::VectorXd& dH, const Eigen::VectorXd& ddH) {
  const int nb = model_.blades, m = model_.basis.modes;
  const Eigen::Vector3d phi = projection_weights(nb, psi);
  // F's share of this point: c N_b S(ψ) D (DI-1), projected.
  Eigen::Matrix<double, 3, 2> S = Eigen::Matrix<double, 3, 2>::Zero();
  S(0, 0) = 1.0, S(1, 1) = std::sin(psi), S(2, 1) = std::cos(psi);
  const Eigen::Vector3d f = (c_ * nb) * (S * ev.disk);
  for (int k = 0; k < 3; ++k) forcing_.segment<3>(3 * k) += w * phi[k] * f;

  // The static term at ν(ψ), with its derivative in (λ, α_s, x).
  using J = Jet<kNu + kInflowUnknowns>;
  const InflowAt in = inflow_inputs(x_, nb, psi);
  const J lam(lambda_, 0), as(alpha_s_, 1);
  J xs[kInflowUnknowns];
  for (int i = 0; i < kInflowUnknowns; ++i) xs[i] = J(x_[i], kNu + i);
  const J mu = aero::hub_plane_mu(model_.aero, as), lf = aero::free_stream_inflow(model_.aero, as);
  const double cn = std::cos(nb * psi), sn = std::sin(nb * psi);
  aero::pitt_peters::Vec3<J> nu;
  nu[0] = lam - lf + cn * xs[2] + sn * xs[3];
  nu[1] = xs[0] + cn * xs[4] + sn * xs[5];
  nu[2] = xs[1] + cn * xs[6] + sn * xs[7];
  const aero::pitt_peters::Vec3<J> L = aero::pitt_peters::static_term(mu, lf, nu);
  for (int k = 0; k < 3; ++k)
    for (int i = 0; i < 3; ++i) {
      static_[3 * k + i] += w * phi[k] * L[i].a;
      dstatic_.row(3 * k + i) += (w * phi[k]) * L[i].v.transpose();
    }
  if (!jac_) return;

  // ∂F/∂z through the disk loads: nodes (p, ṗ, p̈ of the element's nodes), trim controls, inflow.
  const BladeJacobian& Jb = *ev.jac;
  Eigen::Matrix<double, 9, 2> W;
  for (int k = 0; k < 3; ++k) W.middleRows<3>(3 * k) = (w * phi[k] * c_ * nb) * S;
  for (std::size_t a = 0; a < node_column.size(); ++a)
    dforcing_.middleCols(node_column[a], m).noalias() +=
        W * (Jb.disk_p * H[a] + Jb.disk_v * dH[a] + Jb.disk_a * ddH[a]);
  if (nt_ > 0) dforcing_.middleCols(nodes_, nt_).noalias() += W * (Jb.disk_c * dctl_);
  // The inflow unknowns enter the blade through Δλ (control λ) and λₛ, λ_c.
  const Eigen::Matrix<double, 2, kInflowUnknowns> dD =
      Jb.disk_c.col(3) * in.d.row(0) + Jb.disk_nu * in.d.bottomRows<2>();
  dforcing_.rightCols(kInflowUnknowns).noalias() += W * dD;
}

void InflowEquations::finish(Eigen::Matrix<double, 9, 1>& E, Eigen::MatrixXd& dE) const {
  // ⟨φ, M ν̇⟩: the mean rows vanish; ν̇ = N_b (ν^s cos − ν^c sin), so cos rows M N_b ν^s, sin rows
  // −M N_b ν^c (state order ν₀, νₛ, ν_c; x's harmonic pairs at 2 + 2i).
  const Eigen::Matrix3d M = aero::pitt_peters::apparent_mass();
  const int nb = model_.blades;
  Eigen::Matrix<double, 9, kInflowUnknowns> dMnu = Eigen::Matrix<double, 9, kInflowUnknowns>::Zero();
  for (int i = 0; i < 3; ++i) {
    dMnu(3 + i, 3 + 2 * i) = M(i, i) * nb;   // cos row ← ν_i^s
    dMnu(6 + i, 2 + 2 * i) = -M(i, i) * nb;  // sin row ← ν_i^c
  }
  const Eigen::Matrix<double, 9, 1> raw = dMnu * x_ + static_ - forcing_;
  // Scale 1/(2 V̄_T), V̄_T = √(μ² + λ²) at the mean (λ, α_s).
  using J2 = Jet<2>;
  const J2 lam(lambda_, 0), as(alpha_s_, 1);
  const J2 mu = aero::hub_plane_mu(model_.aero, as);
  const J2 scale = 1.0 / (2.0 * sqrt(mu * mu + lam * lam));
  // Rows reordered from (k harmonic, i state) to (ν̄₀, ν̄ₛ, ν̄_c, ν₀^c, ν₀^s, νₛ^c, νₛ^s, ν_c^c, ν_c^s).
  const int order[9] = {0, 1, 2, 3, 6, 4, 7, 5, 8};
  for (int r = 0; r < 9; ++r) E[r] = scale.a * raw[order[r]];
  if (!jac_) return;
  const int cols = nodes_ + nt_ + kInflowUnknowns;
  dE = Eigen::MatrixXd::Zero(9, cols);
  for (int r = 0; r < 9; ++r) {
    const int o = order[r];
    Eigen::RowVectorXd d = -dforcing_.row(o);
    d.tail(kInflowUnknowns) += dMnu.row(o) + dstatic_.row(o).tail(kInflowUnknowns);
    if (trim_lambda_ >= 0) d[nodes_ + trim_lambda_] += dstatic_(o, 0) + raw[o] / scale.a * scale.v[0];
    if (trim_alpha_ >= 0) d[nodes_ + trim_alpha_] += dstatic_(o, 1) + raw[o] / scale.a * scale.v[1];
    dE.row(r) = scale.a * d;
  }
}

}  // namespace rotoropt::response
