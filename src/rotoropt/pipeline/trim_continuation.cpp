#include "rotoropt/pipeline/trim_continuation.hpp"

#include <fmt/format.h>

#include <Eigen/Dense>
#include <cmath>

#include "rotoropt/core/angles.hpp"
#include "rotoropt/core/errors.hpp"

namespace rotoropt::pipeline {

namespace {

struct State {
  Eigen::VectorXd z;  // nodes (modes × time nodes, column-major), then θ0, θ1c, θ1s, α_s, φ_s, λ
  double mu = 0.0;
};

response::TrimVariables trim_of(const Eigen::VectorXd& z, int nx) {
  response::TrimVariables t;
  t.theta0 = z[nx + 0], t.theta1c = z[nx + 1], t.theta1s = z[nx + 2];
  t.alpha_s = z[nx + 3], t.phi_s = z[nx + 4], t.lambda = z[nx + 5];
  return t;
}

}  // namespace

TrimContinuation continue_propulsive_trim(const response::BladeModel& model_in,
                                          const response::VehicleModel& vehicle,
                                          const response::TrimVariables& initial,
                                          const response::ResponseSettings& settings_in, double mu_start,
                                          double mu_target) {
  response::BladeModel model = model_in;
  const response::TimeMesh& time = settings_in.time;
  const int m = model.basis.modes, nx = m * time.nodes(), n = nx + 6;
  response::ResponseSettings settings = settings_in;
  settings.keep_tangent = false;
  const double tol = settings.tolerance > 0.0 ? settings.tolerance : 1e-8;

  TrimContinuation out;
  model.aero.advance_ratio = mu_start;
  const response::PeriodicResponse r0 = response::solve_periodic_response(model, vehicle, initial, settings);
  State y;
  y.z.resize(n);
  y.z.head(nx) = Eigen::Map<const Eigen::VectorXd>(r0.nodes.data(), nx);
  y.z.tail(6) << r0.trim.theta0, r0.trim.theta1c, r0.trim.theta1s, r0.trim.alpha_s, r0.trim.phi_s,
      r0.trim.lambda;
  y.mu = mu_start;
  std::vector<double> arclength;
  auto record = [&](const State& s, double arc) {
    TrimBranchPoint p{s.mu, trim_of(s.z, nx), s.mu / std::cos(s.z[nx + 3]),
                      Eigen::Map<const Eigen::MatrixXd>(s.z.data(), m, time.nodes())};
    out.branch.push_back(p);
    arclength.push_back(arc);
  };
  record(y, 0.0);

  // R(z, μ), optionally with K_t and R_μ.
  Eigen::VectorXd row_scale;
  auto eval = [&](const State& s, bool jac, Eigen::MatrixXd* K, Eigen::VectorXd* Rmu) {
    model.aero.advance_ratio = s.mu;
    response::CoupledSystem sys = response::coupled_system(model, vehicle, time, s.z, initial, jac);
    if (jac) {
      const double h = 1e-6;
      model.aero.advance_ratio = s.mu + h;
      const Eigen::VectorXd Rp = response::coupled_system(model, vehicle, time, s.z, initial, false).residual;
      model.aero.advance_ratio = s.mu - h;
      const Eigen::VectorXd Rm = response::coupled_system(model, vehicle, time, s.z, initial, false).residual;
      *Rmu = (Rp - Rm) / (2 * h);
      *K = std::move(sys.jacobian);
    }
    return sys.residual;
  };
  auto small = [&](const Eigen::VectorXd& R) {
    if (!R.allFinite()) return false;
    double resp = 0.0, trim_r = 0.0;
    for (int i = 0; i < nx; ++i) resp = std::max(resp, std::abs(R[i]) / row_scale[i]);
    for (int k = 0; k < 6; ++k) trim_r = std::max(trim_r, std::abs(R[nx + k]));
    return resp < tol && trim_r < tol;
  };

  // Tangent at y: [K_t R_μ; t_prevᵀ] t = [0; 1], normalised, oriented along t_prev.
  Eigen::MatrixXd K, A(n + 1, n + 1);
  Eigen::VectorXd Rmu;
  eval(y, true, &K, &Rmu);
  row_scale = K.diagonal().head(nx).cwiseAbs().cwiseMax(1e-12);
  Eigen::VectorXd t_prev = Eigen::VectorXd::Zero(n + 1);
  t_prev[n] = 1.0;
  auto tangent = [&](const Eigen::MatrixXd& Kt, const Eigen::VectorXd& Rm) {
    A.topLeftCorner(n, n) = Kt;
    A.topRightCorner(n, 1) = Rm;
    A.bottomRows(1) = t_prev.transpose();
    Eigen::VectorXd rhs = Eigen::VectorXd::Zero(n + 1);
    rhs[n] = 1.0;
    Eigen::VectorXd t = A.partialPivLu().solve(rhs);
    t.normalize();
    if (t.dot(t_prev) < 0) t = -t;
    return t;
  };
  Eigen::VectorXd t = tangent(K, Rmu);

  double ds = 0.02;
  const double ds_min = 1e-4, ds_max = 0.05;
  for (int step = 0; step < kMaxContinuationSteps; ++step) {
    // Predictor, then corrector on the hyperplane normal to t.
    State pred{y.z + ds * t.head(n), y.mu + ds * t[n]};
    State c = pred;
    bool converged = false;
    int iters = 0;
    for (; iters < 10; ++iters) {
      const Eigen::VectorXd R = eval(c, true, &K, &Rmu);
      if (!R.allFinite()) break;
      if (small(R)) {
        converged = true;
        break;
      }
      A.topLeftCorner(n, n) = K;
      A.topRightCorner(n, 1) = Rmu;
      A.bottomRows(1) = t.transpose();
      Eigen::VectorXd g(n + 1);
      g.head(n) = R;
      g[n] = t.head(n).dot(c.z - pred.z) + t[n] * (c.mu - pred.mu);
      const Eigen::VectorXd d = A.partialPivLu().solve(-g);
      if (!d.allFinite()) break;
      c.z += d.head(n);
      c.mu += d[n];
    }
    if (!converged) {
      ds *= 0.5;
      if (ds < ds_min) {
        out.reason = fmt::format("the continuation's corrector failed at step {} from mu = {:.4f}", ds, y.mu);
        break;
      }
      --step;  // a retry is not a new step, but bound the retries by ds_min
      continue;
    }
    const double mu_prev = y.mu;
    y = c;
    eval(y, true, &K, &Rmu);
    t_prev = t;
    t = tangent(K, Rmu);
    record(y, arclength.back() + ds);
    if (iters <= 3) ds = std::min(ds * 1.5, ds_max);  // after record(): ds was this step's length
    if ((y.mu - mu_target) * (mu_prev - mu_target) <= 0.0 && t[n] > 0.0) {
      // Crossed μ_target: solve there from this branch point (response and trim).
      response::ResponseSettings s = settings;
      s.initial_nodes = Eigen::Map<const Eigen::MatrixXd>(y.z.data(), m, time.nodes());
      model.aero.advance_ratio = mu_target;
      const response::PeriodicResponse r =
          response::solve_periodic_response(model, vehicle, trim_of(y.z, nx), s);
      out.reached = true;
      out.nodes = r.nodes;
      out.trim = r.trim;
      return out;
    }
    if (t[n] < 0.0) {
      // μ̇ changed sign: a turning point between the last two points. μ(s) is a parabola through
      // the last three branch points; its vertex is the limit.
      out.fold = true;
      const std::size_t k = out.branch.size();
      double mu_max = 0.0;
      std::size_t imax = 0;
      for (std::size_t i = 0; i < k; ++i)
        if (out.branch[i].mu > mu_max) mu_max = out.branch[i].mu, imax = i;
      out.at_limit = out.branch[imax];
      if (imax > 0 && imax + 1 < k) {  // vertex of the parabola μ(s) through three points
        const double s0 = arclength[imax - 1], s1 = arclength[imax], s2 = arclength[imax + 1];
        const double m0 = out.branch[imax - 1].mu, m1 = out.branch[imax].mu, m2 = out.branch[imax + 1].mu;
        const double d01 = (m1 - m0) / (s1 - s0), d12 = (m2 - m1) / (s2 - s1);
        const double c2 = (d12 - d01) / (s2 - s0), c1 = d01 - c2 * (s0 + s1);  // μ = c2 s² + c1 s + c0
        if (c2 < 0) {
          const double sv = -c1 / (2 * c2);
          mu_max = m1 + (c2 * sv * sv + c1 * sv) - (c2 * s1 * s1 + c1 * s1);
        }
      }
      out.mu_limit = mu_max;
      const TrimBranchPoint& last = out.branch.back();
      out.reason = fmt::format(
          "the trim branch turns back (a fold: the coupled trim tangent is singular) at shaft tilt {:.1f} "
          "deg, "
          "theta0 {:.1f} deg: the forward tilt needed against the fuselage drag grows so fast that the "
          "hub-plane mu = mu_V cos(alpha_s) peaks{}",
          out.at_limit.trim.alpha_s * kDegreesPerRadian, out.at_limit.trim.theta0 * kDegreesPerRadian,
          last.flight_mu > out.at_limit.flight_mu
              ? fmt::format(" while the flight speed mu_V still rises ({:.3f} to {:.3f})",
                            out.at_limit.flight_mu, last.flight_mu)
              : "");
      return out;
    }
  }
  if (out.reason.empty())
    out.reason = fmt::format("the continuation did not reach mu = {:.3f} in {} steps", mu_target,
                             kMaxContinuationSteps);
  out.mu_limit = y.mu;
  out.at_limit = out.branch.back();
  return out;
}

}  // namespace rotoropt::pipeline
