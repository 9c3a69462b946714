// tests/reference/rigid_flap.hpp
//
// INDEPENDENT reference solutions for the rigid, centrally hinged flapping blade
// in forward flight with quasi-steady strip aerodynamics. Header-only, C++20,
// depends only on the standard library and Eigen. It deliberately uses nothing
// from the rotoropt library, so tests of the main code can be checked against it.
//
// =====================================================================================
// CONVENTIONS (nondimensional)
// =====================================================================================
//   Lengths scaled by R, time by 1/Omega (so azimuth psi = t, Omega = 1), masses by m0
//   (uniform blade, m = 1 per unit length), forces by m0 Omega^2 R, moments by
//   m0 Omega^2 R^3.
//   Hub frame: +X_H aft, +Y_H starboard, +Z_H up (right handed). The rotor turns
//   counter-clockwise seen from above, psi = 0 has the blade over the tail (pointing +X_H),
//   so psi = 90 deg is the advancing side (the blade moves toward -X_H, i.e. forward).
//   The helicopter flies toward -X_H, so relative to the hub the air moves with
//   velocity +mu along +X_H (mu = V cos(alpha) / (Omega R)), plus a uniform inflow
//   lambda positive DOWN through the disk (given, constant).
//   Blade radial unit vector e_r = (cos psi, sin psi, 0), tangential (direction of
//   blade motion) e_t = (-sin psi, cos psi, 0). At station x the air velocity relative
//   to the blade element (in the hub plane, before flapping) is
//       -x e_t + mu e_x - lambda e_z,
//   which gives
//       u_T = x + mu sin psi        (tangential, from the leading edge toward the trailing edge)
//       u_R = mu cos psi            (radial, outward)
//   Flap angle beta positive UP. Tilting the blade up by beta rotates its normal to
//   n = (-sin beta) e_r + cos beta e_z, so the flow through the blade, positive DOWN, is
//       u_P = lambda + x beta' + mu beta cos psi       (small beta)
//   (the x beta' term: blade moving up sees air coming from above; the mu beta cos psi
//   term: the radial flow u_R crosses the coned blade, downward, for beta > 0).
//   Pitch theta(psi) = theta0 + theta1c cos psi + theta1s sin psi (no twist).
//
// =====================================================================================
// FLAPPING EQUATION
// =====================================================================================
//   Assumptions: rigid blade, flap hinge on the rotation axis (e = 0), uniform mass,
//   optional root spring K_beta, small angles, quasi-steady strip theory with
//   c_l = a alpha, no stall, no tip loss, no reverse-flow special treatment (the same
//   formula is integrated over 0 <= x <= 1, also where u_T < 0), drag and the radial
//   flow's effect on lift neglected, constant (uniform) inflow lambda.
//
//   Moment of inertia about the hinge  I_b = int_0^1 m x^2 dx = 1/3.
//   Centrifugal restoring moment on a blade element: x * (m x Omega^2) * beta, integrated
//   gives I_b beta; the spring gives K_beta beta. Dynamic equation about the hinge:
//       I_b beta'' + (I_b + K_beta) beta = M_aero
//   =>  beta'' + nu^2 beta = M_aero / I_b,        nu^2 = 1 + K_beta / I_b.
//
//   Angle of attack alpha = theta - u_P/u_T (small inflow angle). Lift per unit span
//   (dimensional) dL/dr = 1/2 rho (Omega R)^2 c a (u_T^2 theta - u_P u_T) (cos of the
//   inflow angle ~ 1, U^2 ~ u_T^2). Its moment about the hinge, divided by
//   I_b Omega^2, with gamma = rho a c R^4 / I_b, is
//
//       beta'' + nu^2 beta = gamma * int_0^1 x * 1/2 (u_T^2 theta - u_P u_T) dx.      (1)
//
//   Radial integrals (s = sin psi, c = cos psi):
//       int x u_T^2 dx          = 1/4 + 2 mu s/3 + mu^2 s^2/2
//       int x u_T dx            = 1/3 + mu s/2
//       int x^2 u_T dx          = 1/4 + mu s/3
//   and int x u_P u_T dx = lambda (1/3 + mu s/2) + beta' (1/4 + mu s/3)
//                          + mu beta c (1/3 + mu s/2).
//   Moving the beta terms to the left, (1) becomes the linear periodic ODE
//
//       beta'' + C(psi) beta' + K(psi) beta = F(psi)                                   (2)
//       C(psi) = (gamma/8) (1 + (4/3) mu sin psi)
//       K(psi) = nu^2 + gamma (mu cos psi / 6 + mu^2 sin psi cos psi / 4)
//              = nu^2 + gamma (mu cos psi / 6 + mu^2 sin 2psi / 8)
//       F(psi) = (gamma/2) [ theta(psi) (1/4 + 2 mu s/3 + mu^2 s^2/2) - lambda (1/3 + mu s/2) ]
//
//   (These are exactly the damping/stiffness coefficients quoted in the brief.)
//   flap_moment_strip() below evaluates the RHS of (1) by Gauss quadrature in x so the
//   analytic integrals can be checked.
//
// =====================================================================================
// THRUST
// =====================================================================================
//   T = N_b * (1/2pi) int_0^2pi int_0^R dL dpsi,  C_T = T / (rho pi R^2 (Omega R)^2),
//   sigma = N_b c / (pi R). Hence
//       C_T / sigma = (a/2) * (1/2pi) int_0^2pi int_0^1 (u_T^2 theta - u_P u_T) dx dpsi  (3)
//   with int u_T^2 dx = 1/3 + mu s + mu^2 s^2, int u_T dx = 1/2 + mu s,
//   int x u_T dx = 1/3 + mu s/2:
//       C_T/sigma = (a/2) < theta (1/3 + mu s + mu^2 s^2) - lambda (1/2 + mu s)
//                          - beta' (1/3 + mu s/2) - mu beta c (1/2 + mu s) >_psi.
//   For ANY 2pi-periodic beta: <beta'> = 0, <s beta'> = -<c beta> (parts), so the
//   beta' and mu beta c / 2 terms cancel and only -mu^2 <beta s c> = -mu^2 beta2s/2
//   survives (beta2s = sin 2psi coefficient):
//       C_T/sigma = (a/2) [ theta0 (1/3 + mu^2/2) + mu theta1s/2 - lambda/2 - mu^2 beta2s/4 ].
//   The first-harmonic solution has beta2s = 0 (beta_2 harmonics neglected), giving the
//   textbook C_T/(sigma a) = theta0/6 (1 + 3/2 mu^2) + mu theta1s/4 - lambda/4.
//   sigma itself does not enter C_T/sigma here because lambda is prescribed; the argument
//   exists only for interface symmetry.
//   The numeric solution evaluates the psi-average in (3) from its beta(psi), beta'(psi).
//
// =====================================================================================
// FIRST-HARMONIC BALANCE (analytic = "closed form")
// =====================================================================================
//   beta = beta0 + beta1c c + beta1s s inserted in (2), projected on 1, 2c, 2s
//   (using <s^2 c^2> = 1/8, <s^4> = 3/8):
//     const: nu^2 beta0                         = gamma [theta0 (1+mu^2)/8 + mu theta1s/6 - lambda/6]
//            (the damping term -gamma mu beta1c/12 and the stiffness term +gamma mu beta1c/12
//             cancel exactly)
//     cos :  (nu^2-1) beta1c + (gamma/8)(1 + mu^2/2) beta1s + gamma mu beta0/6
//                                               = (gamma/8)(1 + mu^2/2) theta1c
//     sin :  (nu^2-1) beta1s - (gamma/8)(1 - mu^2/2) beta1c
//                                               = (gamma/8)[(1 + 3mu^2/2) theta1s + (8/3) mu theta0 - 2 mu
//                                               lambda]
//   For nu = 1 this gives Johnson's (Helicopter Theory, sec. 5.x) classical results
//       beta0          = gamma [theta0 (1+mu^2)/8 + mu theta1s/6 - lambda/6]
//       beta1c + theta1s = -(8/3) mu [theta0 - (3/4) lambda + (3/4) mu theta1s] / (1 - mu^2/2)
//       beta1s - theta1c = -(4/3) mu beta0 / (1 + mu^2/2)
//   Nothing else is dropped in these formulas relative to (2): they are the EXACT first-
//   harmonic balance. The only approximation relative to the true periodic solution of
//   (2) is the neglect of beta_2, beta_3, ... (the 2nd-harmonic coefficients of K and C
//   couple them back into the first harmonics at O(mu^2 .. mu^3)).
//   rigid_flap_closed_form() solves the 3x3 above by hand for general nu^2;
//   rigid_flap_harmonics() does the same projection numerically (trapezoid in psi, exact
//   for trig polynomials) and therefore must agree with it to round-off;
//   rigid_flap_harmonic_balance(..., n_harm) keeps n_harm harmonics and converges to the
//   exact periodic solution (rigid_flap_periodic_numeric) as n_harm grows.
//
// =====================================================================================
// PERIODIC SOLUTION BY SHOOTING, AND FLOQUET
// =====================================================================================
//   State y = (beta, beta'),  y' = A(psi) y + f(psi),  A = [[0, 1], [-K, -C]], f = (0, F).
//   RK4 is linear/affine in y, so one period of N steps is exactly y_N = Phi y_0 + p,
//   where Phi = RK4 propagation of the identity (homogeneous) and p = RK4 propagation
//   of y_0 = 0 with forcing. The periodic initial state is y_0 = (I - Phi)^{-1} p
//   (exists when no Floquet multiplier equals 1). The orbit is then integrated once
//   more and Fourier-analysed with the (spectrally accurate) trapezoid rule.
//   Floquet: the monodromy matrix Phi of the homogeneous part of (2); multipliers
//   Lambda_{1,2} = eig(Phi), characteristic exponents s = ln(Lambda)/(2pi) (principal
//   complex log). Re s = ln|Lambda|/(2pi) is unique; Im s is only defined modulo 1
//   (= modulo Omega), because exp(2pi i k) = 1; the principal log puts Im s in (-1/2, 1/2].
//   Liouville: det Phi = exp(-int_0^2pi C dpsi) = exp(-2pi gamma/8) for all mu (the
//   sin psi part of C averages to zero), so Re s1 + Re s2 = -gamma/8 and, when the
//   multipliers are a complex pair, Re s1 = Re s2 = -gamma/16 exactly, independent of mu.
//   At mu = 0: s = -gamma/16 +- i sqrt(nu^2 - (gamma/16)^2) (mod i).
//
// =====================================================================================
// AERODYNAMIC OPTIONS (AeroOptions; the defaults reproduce everything above exactly)
// =====================================================================================
//   (a) reverse_flow_abs. In the reverse-flow region u_T = x + mu sin psi < 0 (a circle of
//   diameter mu on the retreating side, x < x* = -mu sin psi) the air meets the section from
//   its geometric trailing edge. The air velocity normal to the chord, positive when the air
//   crosses the chord from below, is theta u_T - u_P (small angles); a thin section is pushed
//   in the direction the air crosses it, whichever edge leads, with a force ~ speed times that
//   normal velocity: dL/dr = 1/2 rho c a (theta u_T - u_P) |u_T| (speed U ~ |u_T|). For u_T > 0
//   this is the form used in (1); where u_T < 0 it has the opposite sign. So the factor u_T of
//   the lift numerator in (1) and (3) is replaced by |u_T|:
//       beta'' + nu^2 beta = gamma int_0^1 x 1/2 (theta u_T - u_P34) |u_T| dx           (1')
//       C_T/sigma = (a/2) < int_0^1 (theta u_T - u_P34) |u_T| dx >_psi                      (3')
//   Compared with (1)/(3) the integrand changes sign on 0 < x < min(x*, 1).
//   (b) chord (c/R, pitch-rate lift). The normal velocity is taken at the three-quarter
//   chord, u_P34 = u_P - (c/2) theta', theta' = d theta / d psi = -theta1c sin psi +
//   theta1s cos psi, only in the lift numerator (u_P itself, the flap state, is unchanged).
//   chord = 0 gives u_P34 = u_P.
//
//   |u_T| does not depend on beta, so (1') is still LINEAR in (beta, beta') and can be
//   written as (2) with new coefficients. Since |u_T| is only piecewise polynomial in x,
//   the strip integral is evaluated by 8-point Gauss-Legendre on [0, x*] and [x*, 1]
//   when 0 < x* < 1 (on [0, 1] otherwise; for mu |sin psi| >= 1 the whole blade is on
//   one side). Each piece is a polynomial of degree <= 3 in x, so this is exact. With M
//   the RHS of (1') at given (beta, beta'), exactly by linearity
//       F = M(0, 0),   C = -(M(0, 1) - M(0, 0)),   K = nu^2 - (M(1, 0) - M(0, 0)).
//   Without reverse flow the pitch-rate term is also available analytically:
//       F += (gamma/2) (c/2) theta' (1/3 + mu s/2),
//       thrust integrand += (c/2) theta' (1/2 + mu s),
//   and C, K are unchanged; that analytic form is used unless reverse_flow_abs (or the
//   self-check flag strip_quadrature) is set, so default results are bit-for-bit the old ones.
//
//   Closed forms with reverse flow (0 <= mu <= 1, r := max(0, -mu sin psi) <= 1), derived
//   from int_0^r x^k (r - x) dx and int_0^r x^k (x - r)^2 dx, used only for self-checks:
//       int x^2 |u_T| = 1/4 + mu s/3 + r^4/6        int x |u_T| = 1/3 + mu s/2 + r^3/3
//       int |u_T|     = 1/2 + mu s + r^2            int x u_T|u_T| = 1/4 + 2mu s/3 + mu^2 s^2/2 - r^4/6
//       int u_T|u_T|  = 1/3 + mu s + mu^2 s^2 - 2 r^3/3
//   hence C = (gamma/2)(1/4 + mu s/3 + r^4/6), K = nu^2 + (gamma/2) mu c (1/3 + mu s/2 + r^3/3),
//   F = (gamma/2)[theta (1/4 + 2mu s/3 + mu^2 s^2/2 - r^4/6) - (lambda - (c/2)theta')(1/3 + mu s/2 + r^3/3)].
//   Liouville with reverse flow: <r^4>_psi = mu^4 <max(0,-sin psi)^4> = 3 mu^4/16, so
//       Re s1 + Re s2 = -<C> = -gamma/8 - gamma mu^4/64        (mu <= 1).
//   Thrust change from reverse flow at a FIXED flap motion beta(psi): the default integrand
//   counted with the opposite sign over the reverse-flow region,
//       Delta C_T/sigma|_beta = -(a/2) * 2 < int_0^{x*} (theta u_T - u_P34) u_T dx >_psi
//          (= -a < theta r^3/3 + (lambda - (c/2)theta' + mu beta c) r^2/2 + beta' r^3/6 >, < 0).
//   Between the two PERIODIC solutions, beta itself changes too; the default-model average
//   depends on beta only through -mu^2 beta2s/4 (see THRUST), so
//       C_T,rev - C_T,def = Delta C_T/sigma|_{beta_rev} - (a/2)(mu^2/4)(beta2s,rev - beta2s,def).
//   Floquet exponents do not depend on the chord option (theta' enters only the forcing).
// =====================================================================================
#pragma once

#include <Eigen/Dense>

#include <algorithm>
#include <array>
#include <cmath>
#include <complex>
#include <numbers>
#include <utility>
#include <vector>

namespace rotoropt_ref {

struct RigidFlapSolution {
  double beta0;
  double beta1c;
  double beta1s;
  double CT_over_sigma;
};

struct FloquetRoots {
  std::complex<double> s1, s2;
};

// Aerodynamic options (see AERODYNAMIC OPTIONS in the header comment). The defaults are
// the classical model of eqs. (1)-(3).
struct AeroOptions {
  bool reverse_flow_abs = false;  // lift ~ (theta u_T - u_P34) |u_T| instead of (...) u_T
  double chord = 0.0;             // c/R for the pitch-rate lift u_P34 = u_P - (c/2) theta'
  // Self-check only: evaluate C, K, F and the thrust integrand by the Gauss strip integrals
  // even when the analytic forms apply (no reverse flow).
  bool strip_quadrature = false;
};

namespace rigid_flap_detail {

constexpr double kTwoPi = 2.0 * std::numbers::pi;

// 8-point Gauss-Legendre on [-1, 1] (exact for polynomials of degree <= 15).
constexpr std::array<double, 8> kGL8x = {-0.9602898564975363, -0.7966664774136267, -0.5255324099163290,
                                         -0.1834346424956498, 0.1834346424956498,  0.5255324099163290,
                                         0.7966664774136267,  0.9602898564975363};
constexpr std::array<double, 8> kGL8w = {0.1012285362903763, 0.2223810344533745, 0.3137066458778873,
                                         0.3626837833783620, 0.3626837833783620, 0.3137066458778873,
                                         0.2223810344533745, 0.1012285362903763};

template <class Fn>
double gauss8(const Fn& f, double lo, double hi) {
  const double half = 0.5 * (hi - lo), mid = 0.5 * (hi + lo);
  double sum = 0.0;
  for (int i = 0; i < 8; ++i) sum += kGL8w[i] * f(mid + half * kGL8x[i]);
  return half * sum;
}

// int_0^1 x^k (theta u_T - u_P34) g(u_T) dx, g(u) = |u| (reverse_flow_abs) or u, with
// u_T = x + mu sin psi, u_P = lambda + x beta' + mu beta cos psi, u_P34 = u_P - (c/2) theta'.
// Split at x* = -mu sin psi when 0 < x* < 1 (the integrand is then polynomial on each piece).
inline double strip_integral(int k, double mu, double lambda, double theta, double theta_rate, double psi,
                             double beta, double dbeta, const AeroOptions& opt) {
  const double s = std::sin(psi), c = std::cos(psi);
  auto f = [&](double x) {
    const double uT = x + mu * s;
    const double uP34 = lambda + x * dbeta + mu * beta * c - 0.5 * opt.chord * theta_rate;
    const double g = opt.reverse_flow_abs ? std::abs(uT) : uT;
    double xk = 1.0;
    for (int j = 0; j < k; ++j) xk *= x;
    return xk * (theta * uT - uP34) * g;
  };
  const double xs = -mu * s;
  if (opt.reverse_flow_abs && xs > 0.0 && xs < 1.0) return gauss8(f, 0.0, xs) + gauss8(f, xs, 1.0);
  return gauss8(f, 0.0, 1.0);
}

struct Coeffs {
  double C, K, F;
};

struct Params {
  double gamma, nu2, mu, lambda, theta0, theta1c, theta1s;
  AeroOptions opt{};
  double theta(double psi) const { return theta0 + theta1c * std::cos(psi) + theta1s * std::sin(psi); }
  double theta_rate(double psi) const { return -theta1c * std::sin(psi) + theta1s * std::cos(psi); }
  bool use_strip() const { return opt.reverse_flow_abs || opt.strip_quadrature; }
  // RHS of eq. (1') (flap moment / I_b) by the strip integral, for the given options.
  double moment(double psi, double beta, double dbeta) const {
    return 0.5 * gamma * strip_integral(1, mu, lambda, theta(psi), theta_rate(psi), psi, beta, dbeta, opt);
  }
  // Coefficients of eq. (2).
  Coeffs coeffs(double psi) const {
    if (use_strip()) {
      const double m00 = moment(psi, 0.0, 0.0);
      return {-(moment(psi, 0.0, 1.0) - m00), nu2 - (moment(psi, 1.0, 0.0) - m00), m00};
    }
    const double s = std::sin(psi);
    const double C = gamma / 8.0 * (1.0 + 4.0 / 3.0 * mu * s);
    const double K = nu2 + gamma * (mu * std::cos(psi) / 6.0 + mu * mu * std::sin(2.0 * psi) / 8.0);
    double F = 0.5 * gamma *
               (theta(psi) * (0.25 + 2.0 * mu * s / 3.0 + 0.5 * mu * mu * s * s) -
                lambda * (1.0 / 3.0 + 0.5 * mu * s));
    if (opt.chord != 0.0) F += 0.5 * gamma * 0.5 * opt.chord * theta_rate(psi) * (1.0 / 3.0 + 0.5 * mu * s);
    return {C, K, F};
  }
  double C(double psi) const { return coeffs(psi).C; }
  double K(double psi) const { return coeffs(psi).K; }
  double F(double psi) const { return coeffs(psi).F; }
  // Integrand of the psi-average in eq. (3)/(3') (radially integrated, without a/2).
  double thrust_integrand(double psi, double beta, double dbeta) const {
    if (use_strip()) return strip_integral(0, mu, lambda, theta(psi), theta_rate(psi), psi, beta, dbeta, opt);
    const double s = std::sin(psi), c = std::cos(psi);
    double t = theta(psi) * (1.0 / 3.0 + mu * s + mu * mu * s * s) - lambda * (0.5 + mu * s) -
               dbeta * (1.0 / 3.0 + 0.5 * mu * s) - mu * beta * c * (0.5 + mu * s);
    if (opt.chord != 0.0) t += 0.5 * opt.chord * theta_rate(psi) * (0.5 + mu * s);
    return t;
  }
};

using Vec2 = std::array<double, 2>;

// One RK4 step of y' = A(psi) y + w * f(psi) (w = 0: homogeneous).
inline Vec2 rk4_step(const Params& P, double psi, double h, const Vec2& y, double w) {
  auto rhs = [&](double t, const Vec2& v) -> Vec2 {
    const Coeffs k = P.coeffs(t);
    return {v[1], -k.K * v[0] - k.C * v[1] + w * k.F};
  };
  const Vec2 k1 = rhs(psi, y);
  const Vec2 k2 = rhs(psi + 0.5 * h, {y[0] + 0.5 * h * k1[0], y[1] + 0.5 * h * k1[1]});
  const Vec2 k3 = rhs(psi + 0.5 * h, {y[0] + 0.5 * h * k2[0], y[1] + 0.5 * h * k2[1]});
  const Vec2 k4 = rhs(psi + h, {y[0] + h * k3[0], y[1] + h * k3[1]});
  return {y[0] + h / 6.0 * (k1[0] + 2.0 * k2[0] + 2.0 * k3[0] + k4[0]),
          y[1] + h / 6.0 * (k1[1] + 2.0 * k2[1] + 2.0 * k3[1] + k4[1])};
}

inline Vec2 propagate(const Params& P, Vec2 y, double w, int steps) {
  const double h = kTwoPi / steps;
  for (int i = 0; i < steps; ++i) y = rk4_step(P, i * h, h, y, w);
  return y;
}

inline Eigen::Matrix2d monodromy(const Params& P, int steps) {
  Eigen::Matrix2d Phi;
  for (int j = 0; j < 2; ++j) {
    const Vec2 y = propagate(P, j == 0 ? Vec2{1.0, 0.0} : Vec2{0.0, 1.0}, 0.0, steps);
    Phi(0, j) = y[0];
    Phi(1, j) = y[1];
  }
  return Phi;
}

}  // namespace rigid_flap_detail

// ---------------------------------------------------------------------------------------
// Radial strip integral of the RHS of eq. (1), gamma * int_0^1 x/2 (u_T^2 theta - u_P u_T) dx,
// by n-point Gauss-Legendre (n = 4 is exact: the integrand is a cubic in x). Used only to
// check the analytic coefficients C, K, F: it must equal F - C beta' - (K - nu^2) beta.
// With non-default options: the RHS of eq. (1'), gamma int_0^1 x/2 (theta u_T - u_P34) g(u_T) dx
// (g = |.| with reverse_flow_abs), by split 8-point Gauss; theta_rate = d theta/d psi is used
// only through u_P34 (chord != 0).
// ---------------------------------------------------------------------------------------
inline double flap_moment_strip(double gamma, double mu, double lambda, double theta, double psi, double beta,
                                double dbeta, double theta_rate = 0.0, const AeroOptions& opt = {}) {
  if (opt.reverse_flow_abs || opt.chord != 0.0 || opt.strip_quadrature)
    return 0.5 * gamma *
           rigid_flap_detail::strip_integral(1, mu, lambda, theta, theta_rate, psi, beta, dbeta, opt);
  // 4-point Gauss-Legendre on [-1, 1]
  constexpr std::array<double, 4> xi = {-0.8611363115940526, -0.3399810435848563, 0.3399810435848563,
                                        0.8611363115940526};
  constexpr std::array<double, 4> wi = {0.3478548451374538, 0.6521451548625461, 0.6521451548625461,
                                        0.3478548451374538};
  double sum = 0.0;
  for (int i = 0; i < 4; ++i) {
    const double x = 0.5 * (xi[i] + 1.0);
    const double uT = x + mu * std::sin(psi);
    const double uP = lambda + x * dbeta + mu * beta * std::cos(psi);
    sum += 0.5 * wi[i] * x * 0.5 * (uT * uT * theta - uP * uT);
  }
  return gamma * sum;
}

// ---------------------------------------------------------------------------------------
// Harmonic balance of eq. (2) keeping harmonics 0..n_harm, projected numerically with an
// M-point trapezoid rule in psi (exact for the trig polynomials involved when
// M > 2 n_harm + 4). Returns the coefficient vector
//   [beta0, beta1c, beta1s, beta2c, beta2s, ...] (size 2 n_harm + 1)
// and C_T/sigma from eq. (3) evaluated with the truncated series.
// ---------------------------------------------------------------------------------------
struct RigidFlapHarmonicBalance {
  Eigen::VectorXd coeffs;
  double CT_over_sigma;
};

inline RigidFlapHarmonicBalance rigid_flap_harmonic_balance(double gamma, double nu2, double mu,
                                                            double lambda, double theta0, double theta1c,
                                                            double theta1s, double a, int n_harm) {
  using namespace rigid_flap_detail;
  const Params P{gamma, nu2, mu, lambda, theta0, theta1c, theta1s};
  const int n = 2 * n_harm + 1;
  const int M = std::max(360, 8 * (n_harm + 4));
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(n, n);
  Eigen::VectorXd b = Eigen::VectorXd::Zero(n);
  // basis: phi_0 = 1, phi_{2k-1} = cos k psi, phi_{2k} = sin k psi
  auto basis = [](int j, double psi, double& f, double& df, double& ddf) {
    if (j == 0) {
      f = 1.0;
      df = ddf = 0.0;
      return;
    }
    const int k = (j + 1) / 2;
    const double ck = std::cos(k * psi), sk = std::sin(k * psi);
    if (j % 2 == 1) {
      f = ck;
      df = -k * sk;
      ddf = -k * k * ck;
    } else {
      f = sk;
      df = k * ck;
      ddf = -k * k * sk;
    }
  };
  std::vector<double> phi(n), dphi(n), ddphi(n);
  for (int m = 0; m < M; ++m) {
    const double psi = kTwoPi * m / M;
    const double C = P.C(psi), K = P.K(psi), F = P.F(psi);
    for (int j = 0; j < n; ++j) basis(j, psi, phi[j], dphi[j], ddphi[j]);
    for (int i = 0; i < n; ++i) {
      const double wt = (i == 0 ? 1.0 : 2.0) * phi[i] / M;  // projection weight
      for (int j = 0; j < n; ++j) A(i, j) += wt * (ddphi[j] + C * dphi[j] + K * phi[j]);
      b(i) += wt * F;
    }
  }
  RigidFlapHarmonicBalance out;
  out.coeffs = A.partialPivLu().solve(b);
  double ct = 0.0;
  for (int m = 0; m < M; ++m) {
    const double psi = kTwoPi * m / M;
    double beta = 0.0, dbeta = 0.0;
    for (int j = 0; j < n; ++j) {
      double f, df, ddf;
      basis(j, psi, f, df, ddf);
      beta += out.coeffs(j) * f;
      dbeta += out.coeffs(j) * df;
    }
    ct += P.thrust_integrand(psi, beta, dbeta);
  }
  out.CT_over_sigma = 0.5 * a * ct / M;
  return out;
}

// First-harmonic balance (beta_2 and higher neglected), numerical projection.
inline RigidFlapSolution rigid_flap_harmonics(double gamma, double nu2, double mu, double lambda,
                                              double theta0, double theta1c, double theta1s,
                                              [[maybe_unused]] double sigma,
                                              double a = 2.0 * std::numbers::pi) {
  const auto hb = rigid_flap_harmonic_balance(gamma, nu2, mu, lambda, theta0, theta1c, theta1s, a, 1);
  return {hb.coeffs(0), hb.coeffs(1), hb.coeffs(2), hb.CT_over_sigma};
}

// Closed-form first-harmonic solution (analytic projection, see header comment); for
// nu2 = 1 identical to Johnson's textbook formulas.
inline RigidFlapSolution rigid_flap_closed_form(double gamma, double nu2, double mu, double lambda,
                                                double theta0, double theta1c, double theta1s,
                                                [[maybe_unused]] double sigma,
                                                double a = 2.0 * std::numbers::pi) {
  const double mu2 = mu * mu;
  const double g8 = gamma / 8.0;
  const double beta0 = gamma * (theta0 * (1.0 + mu2) / 8.0 + mu * theta1s / 6.0 - lambda / 6.0) / nu2;
  // [ (nu2-1)            g8 (1+mu2/2) ] [b1c]   [Fc]
  // [ -g8 (1-mu2/2)      (nu2-1)      ] [b1s] = [Fs]
  const double Fc = g8 * (1.0 + 0.5 * mu2) * theta1c - gamma * mu * beta0 / 6.0;
  const double Fs = g8 * ((1.0 + 1.5 * mu2) * theta1s + 8.0 / 3.0 * mu * theta0 - 2.0 * mu * lambda);
  const double a11 = nu2 - 1.0, a12 = g8 * (1.0 + 0.5 * mu2);
  const double a21 = -g8 * (1.0 - 0.5 * mu2), a22 = nu2 - 1.0;
  const double det = a11 * a22 - a12 * a21;
  const double beta1c = (Fc * a22 - a12 * Fs) / det;
  const double beta1s = (a11 * Fs - a21 * Fc) / det;
  const double ct = 0.5 * a * (theta0 * (1.0 / 3.0 + 0.5 * mu2) + 0.5 * mu * theta1s - 0.5 * lambda);
  return {beta0, beta1c, beta1s, ct};
}

// ---------------------------------------------------------------------------------------
// Exact periodic solution of eq. (2) by RK4 shooting (see header). Also returns the
// sampled orbit if requested (beta_out/dbeta_out at psi_i = 2 pi i / steps, i < steps).
// ---------------------------------------------------------------------------------------
struct RigidFlapOrbit {
  std::vector<double> beta, dbeta;  // samples at psi_i = 2 pi i / steps
  // Fourier coefficient of beta: k = 0 -> mean; cos_part true -> beta_kc, false -> beta_ks.
  double fourier(int k, bool cos_part) const {
    const int N = static_cast<int>(beta.size());
    double s = 0.0;
    for (int i = 0; i < N; ++i) {
      const double psi = rigid_flap_detail::kTwoPi * i / N;
      s += beta[i] * (k == 0 ? 1.0 : 2.0 * (cos_part ? std::cos(k * psi) : std::sin(k * psi)));
    }
    return s / N;
  }
};

inline RigidFlapOrbit rigid_flap_periodic_orbit(double gamma, double nu2, double mu, double lambda,
                                                double theta0, double theta1c, double theta1s,
                                                int steps = 4000, const AeroOptions& opt = {}) {
  using namespace rigid_flap_detail;
  const Params P{gamma, nu2, mu, lambda, theta0, theta1c, theta1s, opt};
  const Eigen::Matrix2d Phi = monodromy(P, steps);
  const Vec2 p = propagate(P, {0.0, 0.0}, 1.0, steps);
  const Eigen::Vector2d y0 =
      (Eigen::Matrix2d::Identity() - Phi).partialPivLu().solve(Eigen::Vector2d(p[0], p[1]));
  RigidFlapOrbit orbit;
  orbit.beta.resize(steps);
  orbit.dbeta.resize(steps);
  Vec2 y{y0(0), y0(1)};
  const double h = kTwoPi / steps;
  for (int i = 0; i < steps; ++i) {
    orbit.beta[i] = y[0];
    orbit.dbeta[i] = y[1];
    y = rk4_step(P, i * h, h, y, 1.0);
  }
  return orbit;
}

inline RigidFlapSolution rigid_flap_periodic_numeric(double gamma, double nu2, double mu, double lambda,
                                                     double theta0, double theta1c, double theta1s,
                                                     [[maybe_unused]] double sigma,
                                                     double a = 2.0 * std::numbers::pi, int steps = 4000,
                                                     const AeroOptions& opt = {}) {
  using namespace rigid_flap_detail;
  const Params P{gamma, nu2, mu, lambda, theta0, theta1c, theta1s, opt};
  const RigidFlapOrbit orb =
      rigid_flap_periodic_orbit(gamma, nu2, mu, lambda, theta0, theta1c, theta1s, steps, opt);
  double ct = 0.0;
  for (int i = 0; i < steps; ++i) ct += P.thrust_integrand(kTwoPi * i / steps, orb.beta[i], orb.dbeta[i]);
  return {orb.fourier(0, true), orb.fourier(1, true), orb.fourier(1, false), 0.5 * a * ct / steps};
}

// ---------------------------------------------------------------------------------------
// Floquet characteristic exponents of the homogeneous part of eq. (2).
// s = ln(Lambda)/(2 pi), principal log: Im s in (-1/2, 1/2] (defined modulo 1).
// Ordering: s1 has the larger imaginary part (for a complex pair s1 = conj(s2), Im s1 > 0);
// for real multipliers with equal Im, s1 has the larger real part.
// ---------------------------------------------------------------------------------------
// With options: the homogeneous part of eq. (1') (C, K from the strip integrals; the chord
// option does not enter).
inline FloquetRoots rigid_flap_floquet(double gamma, double nu2, double mu, int steps = 4000,
                                       const AeroOptions& opt = {}) {
  using namespace rigid_flap_detail;
  const Params P{gamma, nu2, mu, 0.0, 0.0, 0.0, 0.0, opt};
  const Eigen::Matrix2d Phi = monodromy(P, steps);
  const double tr = Phi.trace(), det = Phi.determinant();
  const std::complex<double> disc = std::sqrt(std::complex<double>(0.25 * tr * tr - det, 0.0));
  const std::complex<double> L1 = 0.5 * tr + disc, L2 = 0.5 * tr - disc;
  std::complex<double> s1 = std::log(L1) / kTwoPi, s2 = std::log(L2) / kTwoPi;
  if (s2.imag() > s1.imag() || (s2.imag() == s1.imag() && s2.real() > s1.real())) std::swap(s1, s2);
  return {s1, s2};
}

// ---------------------------------------------------------------------------------------
// The same physics as the main code's section aerodynamics (reverse flow with |u_T|,
// three-quarter-chord pitch-rate lift with chord c/R), rigid blade, uniform inflow:
// the exact periodic solution of eq. (1') by shooting.
// ---------------------------------------------------------------------------------------
inline RigidFlapSolution rigid_flap_reference_rotoropt(double gamma, double nu2, double mu, double lambda,
                                                       double theta0, double theta1c, double theta1s,
                                                       double chord, double a = 2.0 * std::numbers::pi) {
  AeroOptions opt;
  opt.reverse_flow_abs = true;
  opt.chord = chord;
  return rigid_flap_periodic_numeric(gamma, nu2, mu, lambda, theta0, theta1c, theta1s, 0.0, a, 4000, opt);
}

}  // namespace rotoropt_ref
