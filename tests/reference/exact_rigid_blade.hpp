// tests/reference/exact_rigid_blade.hpp
//
// INDEPENDENT references for the rigid blade with EXACT (large-angle) hinge kinematics.
// Header-only, standard library and Eigen only; nothing from the rotoropt library.
// Units and frames as in rigid_flap.hpp: lengths by R, time by 1/Ω (ψ = t), m = 1 per length,
// rotating frame x out, y toward the leading edge, z up; hinges on the rotation axis (e = 0),
// I_b = ∫ x² dx = 1/3.
//
// (1) Flapping in forward flight. Flap angle β about the hinge, linear lift
//     with a small inflow angle, pitch-rate lift at the three-quarter chord:
//       β'' + sin β cos β + (K_β / I_b) sin β cos β = (γ/2) ∫₀¹ x (u_T² θ − u_P¾ u_T) dx,
//       u_T = x cos β + μ sin ψ,  u_P¾ = λ cos β + x β' + μ sin β cos ψ − (c/2) θ',
//     (u_T, u_P the air velocity components along −e2 and −e3 of the flapped blade; the root spring,
//     if any, is ½ K_β sin²β, a spring on the root slope w' = sin β). Periodic orbit by Newton
//     shooting on RK4 over one revolution; tip w = sin β (the blade is inextensible, length 1).
//
// (2) Flap–lag in hover. Lag ζ about z first, then flap β about the lagged −y:
//       e1 = (cβ cζ, cβ sζ, sβ),  e2 = (−sζ, cζ, 0),  e3 = (−sβ cζ, −sβ sζ, cβ),
//     element at r = x e1, so the root slopes are w' = sin β, v' = cos β sin ζ. Root springs
//     ½ K_β w'² + ½ K_ζ v'² (on the slopes). Equations by virtual work, δr = x (cβ e2 δζ + e3 δβ):
//       ∫₀¹ x Jᵀ (a − F) dx + ∂V/∂q = 0,  J = [cβ e2, e3],  q = (ζ, β),
//       a = r̈ + 2 ẑ × ṙ + ẑ × (ẑ × r)   (rotating frame, Ω = 1).
//     Air velocity relative to the element W = −ṙ − ẑ × r − λ ẑ; u_T = −W·e2, u_P = −W·e3,
//     u_R = W·e1; quasi-steady airloads per length, q_a = γ / (6a):
//       F·e3 = q_a a (θ u_T − u_P) u_T,  F·e2 = −q_a [a (θ u_T − u_P) u_P + c_d u_T²],
//       F·e1 = q_a c_d u_R u_T.
//     Equilibrium by Newton; M, C, K by central differences of the residual; roots from the
//     4 × 4 state matrix.
#pragma once

#include <Eigen/Dense>

#include <array>
#include <cmath>
#include <complex>
#include <numbers>
#include <vector>

namespace rotoropt_ref::exact {

namespace detail {

// 4-point Gauss–Legendre on [0, 1]: exact for the cubic strip integrands below.
constexpr std::array<double, 4> kX = {0.0694318442029737, 0.3300094782075719, 0.6699905217924281,
                                      0.9305681557970263};
constexpr std::array<double, 4> kW = {0.1739274225337269, 0.3260725774662731, 0.3260725774662731,
                                      0.1739274225337269};

}  // namespace detail

// ---------------------------------------------------------------------------------------------
// (1) Exact-kinematics flapping in forward flight.
// ---------------------------------------------------------------------------------------------
struct FlapCase {
  double gamma = 5.5, mu = 0.3, lambda = 0.0;
  double theta0 = 0.0, theta1c = 0.0, theta1s = 0.0;
  double chord = 0.0;   // c/R, pitch-rate lift
  double K_beta = 0.0;  // root spring on w' = sin β
  double theta(double psi) const { return theta0 + theta1c * std::cos(psi) + theta1s * std::sin(psi); }
  double theta_rate(double psi) const { return -theta1c * std::sin(psi) + theta1s * std::cos(psi); }
  // β'' as a function of (ψ, β, β').
  double accel(double psi, double b, double db) const {
    const double cb = std::cos(b), sb = std::sin(b), s = std::sin(psi), c = std::cos(psi);
    const double th = theta(psi);
    double m = 0.0;
    for (int i = 0; i < 4; ++i) {
      const double x = detail::kX[i];
      const double uT = x * cb + mu * s;
      const double uP = lambda * cb + x * db + mu * sb * c - 0.5 * chord * theta_rate(psi);
      m += detail::kW[i] * x * (uT * uT * th - uP * uT);
    }
    return 0.5 * gamma * m - (1.0 + 3.0 * K_beta) * sb * cb;
  }
};

struct FlapOrbit {
  std::vector<double> beta, dbeta;  // at ψ_i = 2π i / N
  // Harmonic of the tip deflection w = sin β: k = 0 mean, else cos (cos_part) or sin k ψ.
  double tip(int k, bool cos_part) const {
    const int N = static_cast<int>(beta.size());
    double s = 0.0;
    for (int i = 0; i < N; ++i) {
      const double psi = 2.0 * std::numbers::pi * i / N;
      const double f = k == 0 ? 1.0 : 2.0 * (cos_part ? std::cos(k * psi) : std::sin(k * psi));
      s += std::sin(beta[i]) * f;
    }
    return s / N;
  }
};

inline std::array<double, 2> flap_period(const FlapCase& P, std::array<double, 2> y, int steps,
                                         FlapOrbit* orbit = nullptr) {
  const double h = 2.0 * std::numbers::pi / steps;
  auto f = [&](double t, const std::array<double, 2>& v) -> std::array<double, 2> {
    return {v[1], P.accel(t, v[0], v[1])};
  };
  for (int i = 0; i < steps; ++i) {
    if (orbit) orbit->beta.push_back(y[0]), orbit->dbeta.push_back(y[1]);
    const double t = i * h;
    const auto k1 = f(t, y);
    const auto k2 = f(t + 0.5 * h, {y[0] + 0.5 * h * k1[0], y[1] + 0.5 * h * k1[1]});
    const auto k3 = f(t + 0.5 * h, {y[0] + 0.5 * h * k2[0], y[1] + 0.5 * h * k2[1]});
    const auto k4 = f(t + h, {y[0] + h * k3[0], y[1] + h * k3[1]});
    for (int j = 0; j < 2; ++j) y[j] += h / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]);
  }
  return y;
}

// The periodic orbit: Newton on y(2π) − y(0) = 0 with a central-difference Jacobian.
inline FlapOrbit flap_orbit(const FlapCase& P, int steps = 2000) {
  Eigen::Vector2d y(0.0, 0.0);
  auto defect = [&](const Eigen::Vector2d& v) {
    const auto e = flap_period(P, {v[0], v[1]}, steps);
    return Eigen::Vector2d(e[0] - v[0], e[1] - v[1]);
  };
  for (int it = 0; it < 30; ++it) {
    const Eigen::Vector2d d = defect(y);
    if (d.norm() < 1e-14) break;
    Eigen::Matrix2d J;
    for (int j = 0; j < 2; ++j) {
      Eigen::Vector2d yp = y, ym = y;
      yp[j] += 1e-6, ym[j] -= 1e-6;
      J.col(j) = (defect(yp) - defect(ym)) / 2e-6;
    }
    y -= J.partialPivLu().solve(d);
  }
  FlapOrbit o;
  flap_period(P, {y[0], y[1]}, steps, &o);
  return o;
}

// ---------------------------------------------------------------------------------------------
// (2) Exact-kinematics flap–lag in hover.
// ---------------------------------------------------------------------------------------------
struct FlapLagCase {
  double gamma = 5.0, cl_alpha = 2.0 * std::numbers::pi, cd0 = 0.01, lambda = 0.05, theta = 0.0;
  double K_beta = 0.0, K_zeta = 0.0;  // springs on w' and v' at the root

  using V3 = Eigen::Vector3d;
  // Residual of the two equations (ζ, β) at q, q̇, q̈.
  Eigen::Vector2d residual(const Eigen::Vector2d& q, const Eigen::Vector2d& qd,
                           const Eigen::Vector2d& qdd) const {
    const double z = q[0], b = q[1], cz = std::cos(z), sz = std::sin(z), cb = std::cos(b), sb = std::sin(b);
    const V3 e1(cb * cz, cb * sz, sb), e2(-sz, cz, 0.0), e3(-sb * cz, -sb * sz, cb), ez(0.0, 0.0, 1.0);
    // Columns of J = ∂e1/∂q and the second derivatives of e1.
    const V3 Jz = cb * e2, Jb = e3;
    const V3 Hzz(-cb * cz, -cb * sz, 0.0), Hzb(sb * sz, -sb * cz, 0.0), Hbb = -e1;
    const V3 e1d = Jz * qd[0] + Jb * qd[1];
    const V3 e1dd = Jz * qdd[0] + Jb * qdd[1] + Hzz * (qd[0] * qd[0]) + 2.0 * Hzb * (qd[0] * qd[1]) +
                    Hbb * (qd[1] * qd[1]);
    const double qa = gamma / (6.0 * cl_alpha);
    Eigen::Vector2d R = Eigen::Vector2d::Zero();
    for (int i = 0; i < 4; ++i) {
      const double x = detail::kX[i];
      const V3 r = x * e1, rd = x * e1d, rdd = x * e1dd;
      const V3 a = rdd + 2.0 * ez.cross(rd) + ez.cross(ez.cross(r));
      const V3 W = -rd - ez.cross(r) - lambda * ez;
      const double uT = -W.dot(e2), uP = -W.dot(e3), uR = W.dot(e1);
      const double circ = cl_alpha * (theta * uT - uP);
      const V3 F = qa * (cd0 * uR * uT * e1 - (circ * uP + cd0 * uT * uT) * e2 + circ * uT * e3);
      const V3 f = a - F;
      R += detail::kW[i] * x * Eigen::Vector2d(Jz.dot(f), Jb.dot(f));
    }
    const double vp = cb * sz, wp = sb;
    R[0] += K_zeta * vp * (cb * cz);
    R[1] += K_beta * wp * cb + K_zeta * vp * (-sb * sz);
    return R;
  }

  Eigen::Vector2d equilibrium() const {
    Eigen::Vector2d q(0.0, 0.0);
    const Eigen::Vector2d o = Eigen::Vector2d::Zero();
    for (int it = 0; it < 50; ++it) {
      const Eigen::Vector2d r = residual(q, o, o);
      if (r.norm() < 1e-15) break;
      Eigen::Matrix2d J;
      for (int j = 0; j < 2; ++j) {
        Eigen::Vector2d qp = q, qm = q;
        qp[j] += 1e-7, qm[j] -= 1e-7;
        J.col(j) = (residual(qp, o, o) - residual(qm, o, o)) / 2e-7;
      }
      q -= J.partialPivLu().solve(r);
    }
    return q;
  }

  struct Roots {
    Eigen::Vector2d q0;              // equilibrium (ζ0, β0)
    std::complex<double> lag, flap;  // the root of each mode with positive imaginary part
  };

  // Linearization about the equilibrium by central differences, then eigenvalues of the state
  // matrix; each complex pair is assigned to the coordinate that dominates its eigenvector
  // (weighted by the uncoupled stiffness, so both coordinates compare as energies).
  Roots roots(double h = 1e-6) const {
    Roots out;
    out.q0 = equilibrium();
    const Eigen::Vector2d o = Eigen::Vector2d::Zero();
    Eigen::Matrix2d M, C, K;
    for (int j = 0; j < 2; ++j) {
      Eigen::Vector2d p = o, m = o;
      p[j] = h, m[j] = -h;
      K.col(j) = (residual(out.q0 + p, o, o) - residual(out.q0 + m, o, o)) / (2 * h);
      C.col(j) = (residual(out.q0, p, o) - residual(out.q0, m, o)) / (2 * h);
      M.col(j) = (residual(out.q0, o, p) - residual(out.q0, o, m)) / (2 * h);
    }
    Eigen::Matrix4d A = Eigen::Matrix4d::Zero();
    A.topRightCorner<2, 2>().setIdentity();
    A.bottomLeftCorner<2, 2>() = -M.inverse() * K;
    A.bottomRightCorner<2, 2>() = -M.inverse() * C;
    Eigen::EigenSolver<Eigen::Matrix4d> es(A);
    for (int k = 0; k < 4; ++k) {
      const std::complex<double> s = es.eigenvalues()[k];
      if (s.imag() <= 0.0) continue;
      const Eigen::Vector4cd v = es.eigenvectors().col(k);
      const double lag = std::abs(v[0]) * std::sqrt(std::abs(K(0, 0))),
                   flap = std::abs(v[1]) * std::sqrt(std::abs(K(1, 1)));
      (lag > flap ? out.lag : out.flap) = s;
    }
    return out;
  }
};

}  // namespace rotoropt_ref::exact
