// Self-test of the independent rigid-flap reference solutions (tests/reference/rigid_flap.hpp).
#include "reference/rigid_flap.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

namespace {

using namespace rotoropt_ref;

constexpr double kPi = std::numbers::pi;
constexpr double kDeg = kPi / 180.0;

// Reference case of the brief.
constexpr double kGamma = 5.5, kMu = 0.3, kLambda = 0.04, kTheta0 = 8.0 * kDeg, kTheta1c = 0.0,
                 kTheta1s = -4.0 * kDeg, kSigma = 0.07;

// Time-march the rigid flap equation one revolution at a time from rest until the state at ψ = 0
// repeats to 1e-14 (at most 200 revolutions, counted in `revolutions`).
rigid_flap_detail::Vec2 march_to_periodic(const rigid_flap_detail::Params& P, int steps, int& revolutions) {
  rigid_flap_detail::Vec2 y{0.0, 0.0}, yprev{1.0, 1.0};
  revolutions = 0;
  while (revolutions < 200 && (std::abs(y[0] - yprev[0]) > 1e-14 || std::abs(y[1] - yprev[1]) > 1e-14)) {
    yprev = y;
    y = rigid_flap_detail::propagate(P, y, 1.0, steps);
    ++revolutions;
  }
  return y;
}

void print(const char* tag, const RigidFlapSolution& s) {
  std::printf("  %-22s beta0=%.10f beta1c=%.10f beta1s=%.10f CT/sigma=%.10f\n", tag, s.beta0, s.beta1c,
              s.beta1s, s.CT_over_sigma);
}

// The analytic coefficients C, K, F of eq. (2) reproduce the raw strip integral (1).
TEST(ReferenceRigidFlap, StripIntegralMatchesAnalyticCoefficients) {
  const double nu2 = 1.1;
  for (double mu : {0.0, 0.3, 0.8, 1.3}) {
    for (double psi : {0.0, 0.7, 2.1, 3.9, 5.5}) {
      const double beta = 0.07, dbeta = -0.03;
      const double th0 = 0.1, th1c = 0.02, th1s = -0.05, lam = 0.04;
      const double theta = th0 + th1c * std::cos(psi) + th1s * std::sin(psi);
      const double strip = flap_moment_strip(kGamma, mu, lam, theta, psi, beta, dbeta);
      const double C = kGamma / 8.0 * (1.0 + 4.0 / 3.0 * mu * std::sin(psi));
      const double K = nu2 + kGamma * (mu * std::cos(psi) / 6.0 + mu * mu * std::sin(2.0 * psi) / 8.0);
      const double s = std::sin(psi);
      const double F =
          0.5 * kGamma *
          (theta * (0.25 + 2.0 * mu * s / 3.0 + 0.5 * mu * mu * s * s) - lam * (1.0 / 3.0 + 0.5 * mu * s));
      EXPECT_NEAR(strip, F - C * dbeta - (K - nu2) * beta, 1e-14) << "mu=" << mu << " psi=" << psi;
    }
  }
}

// Numerical first-harmonic projection == analytic closed form (== Johnson for nu = 1).
TEST(ReferenceRigidFlap, HarmonicBalanceEqualsClosedForm) {
  for (double nu2 : {1.0, 1.21}) {
    for (double mu : {0.0, 0.15, 0.3, 0.5}) {
      const auto hb = rigid_flap_harmonics(kGamma, nu2, mu, kLambda, kTheta0, 0.01, kTheta1s, kSigma);
      const auto cf = rigid_flap_closed_form(kGamma, nu2, mu, kLambda, kTheta0, 0.01, kTheta1s, kSigma);
      EXPECT_NEAR(hb.beta0, cf.beta0, 1e-13);
      EXPECT_NEAR(hb.beta1c, cf.beta1c, 1e-13);
      EXPECT_NEAR(hb.beta1s, cf.beta1s, 1e-13);
      EXPECT_NEAR(hb.CT_over_sigma, cf.CT_over_sigma, 1e-13);
    }
  }
  // Johnson's textbook formulas (nu = 1, e = 0, no twist), typed independently.
  const double g = kGamma, m = kMu, th0 = kTheta0, th1c = 0.01, th1s = kTheta1s, l = kLambda;
  const double b0 = g * (th0 * (1 + m * m) / 8 + m * th1s / 6 - l / 6);
  const double b1c = -th1s - 8.0 / 3.0 * m * (th0 - 0.75 * l + 0.75 * m * th1s) / (1 - 0.5 * m * m);
  const double b1s = th1c - 4.0 / 3.0 * m * b0 / (1 + 0.5 * m * m);
  const double ct = 2 * kPi * (th0 / 6 * (1 + 1.5 * m * m) + m * th1s / 4 - l / 4);
  const auto cf = rigid_flap_closed_form(g, 1.0, m, l, th0, th1c, th1s, kSigma);
  EXPECT_NEAR(cf.beta0, b0, 1e-14);
  EXPECT_NEAR(cf.beta1c, b1c, 1e-14);
  EXPECT_NEAR(cf.beta1s, b1s, 1e-14);
  EXPECT_NEAR(cf.CT_over_sigma, ct, 1e-14);
}

// Hover: the first-harmonic solution is the exact periodic solution.
TEST(ReferenceRigidFlap, HoverNumericEqualsHarmonicBalance) {
  for (double nu2 : {1.0, 1.21}) {
    const auto hb = rigid_flap_harmonics(kGamma, nu2, 0.0, kLambda, kTheta0, 0.02, kTheta1s, kSigma);
    const auto nm = rigid_flap_periodic_numeric(kGamma, nu2, 0.0, kLambda, kTheta0, 0.02, kTheta1s, kSigma);
    EXPECT_NEAR(nm.beta0, hb.beta0, 1e-11);
    EXPECT_NEAR(nm.beta1c, hb.beta1c, 1e-11);
    EXPECT_NEAR(nm.beta1s, hb.beta1s, 1e-11);
    EXPECT_NEAR(nm.CT_over_sigma, hb.CT_over_sigma, 1e-11);
  }
}

// Forward flight: multi-harmonic balance converges to the shooting solution; the
// first-harmonic (= closed form) result is within a few percent; thrust identity holds.
TEST(ReferenceRigidFlap, ForwardFlightReferenceCase) {
  const double nu2 = 1.0;
  const auto cf = rigid_flap_closed_form(kGamma, nu2, kMu, kLambda, kTheta0, kTheta1c, kTheta1s, kSigma);
  const auto hb1 = rigid_flap_harmonics(kGamma, nu2, kMu, kLambda, kTheta0, kTheta1c, kTheta1s, kSigma);
  const auto nm = rigid_flap_periodic_numeric(kGamma, nu2, kMu, kLambda, kTheta0, kTheta1c, kTheta1s, kSigma);
  const auto nm2 = rigid_flap_periodic_numeric(kGamma, nu2, kMu, kLambda, kTheta0, kTheta1c, kTheta1s, kSigma,
                                               2 * kPi, 8000);
  const auto hb10 =
      rigid_flap_harmonic_balance(kGamma, nu2, kMu, kLambda, kTheta0, kTheta1c, kTheta1s, 2 * kPi, 10);
  std::printf("gamma=5.5 nu=1 mu=0.3 lambda=0.04 th0=8deg th1c=0 th1s=-4deg:\n");
  print("closed form (Johnson)", cf);
  print("harmonic balance n=1", hb1);
  print("harmonic balance n=10", {hb10.coeffs(0), hb10.coeffs(1), hb10.coeffs(2), hb10.CT_over_sigma});
  print("RK4 shooting 4000", nm);
  print("RK4 shooting 8000", nm2);
  std::printf("  HB10: beta2c=%.3e beta2s=%.3e beta3c=%.3e beta3s=%.3e\n", hb10.coeffs(3), hb10.coeffs(4),
              hb10.coeffs(5), hb10.coeffs(6));

  // numeric is converged in step size
  EXPECT_NEAR(nm.beta0, nm2.beta0, 1e-11);
  EXPECT_NEAR(nm.beta1c, nm2.beta1c, 1e-11);
  EXPECT_NEAR(nm.beta1s, nm2.beta1s, 1e-11);
  EXPECT_NEAR(nm.CT_over_sigma, nm2.CT_over_sigma, 1e-11);
  // multi-harmonic balance == exact periodic solution
  EXPECT_NEAR(hb10.coeffs(0), nm.beta0, 1e-10);
  EXPECT_NEAR(hb10.coeffs(1), nm.beta1c, 1e-10);
  EXPECT_NEAR(hb10.coeffs(2), nm.beta1s, 1e-10);
  EXPECT_NEAR(hb10.CT_over_sigma, nm.CT_over_sigma, 1e-10);
  // first-harmonic truncation: within a few percent of the exact solution
  EXPECT_NEAR(hb1.beta0, nm.beta0, 0.02 * std::abs(nm.beta0));
  EXPECT_NEAR(hb1.beta1c, nm.beta1c, 0.03 * std::abs(nm.beta1c));
  EXPECT_NEAR(hb1.beta1s, nm.beta1s, 0.05 * std::abs(nm.beta1s));
  EXPECT_NEAR(hb1.CT_over_sigma, nm.CT_over_sigma, 0.01 * std::abs(nm.CT_over_sigma));
  // C_T/sigma = (a/2)[th0(1/3+mu^2/2) + mu th1s/2 - lambda/2 - mu^2 beta2s/4] for any periodic beta
  const auto orbit = rigid_flap_periodic_orbit(kGamma, nu2, kMu, kLambda, kTheta0, kTheta1c, kTheta1s);
  const double b2s = orbit.fourier(2, false);
  EXPECT_NEAR(b2s, hb10.coeffs(4), 1e-10);
  EXPECT_NEAR(nm.CT_over_sigma, cf.CT_over_sigma - kPi * kMu * kMu * b2s / 4.0, 1e-12);
}

// Independent of the shooting shortcut: brute-force time marching from rest settles on the
// same periodic orbit.
TEST(ReferenceRigidFlap, TimeMarchingConvergesToShootingSolution) {
  using namespace rotoropt_ref::rigid_flap_detail;
  const double nu2 = 1.21;
  const Params P{kGamma, nu2, kMu, kLambda, kTheta0, kTheta1c, kTheta1s};
  const int steps = 2000;
  int rev = 0;
  const Vec2 y = march_to_periodic(P, steps, rev);
  const auto orbit = rigid_flap_periodic_orbit(kGamma, nu2, kMu, kLambda, kTheta0, kTheta1c, kTheta1s, steps);
  EXPECT_LT(rev, 200);
  EXPECT_NEAR(y[0], orbit.beta[0], 1e-13);
  EXPECT_NEAR(y[1], orbit.dbeta[0], 1e-13);
}

// Floquet: hover analytic roots, step convergence, Liouville identity in forward flight.
TEST(ReferenceRigidFlap, Floquet) {
  for (double nu2 : {1.0, 1.21, 1.5}) {
    const auto r = rigid_flap_floquet(kGamma, nu2, 0.0);
    const double re = -kGamma / 16.0;
    const double im = std::sqrt(nu2 - re * re);
    // Im s is defined only modulo 1 (exp(2 pi i k) = 1); the principal log returns the
    // representative in (-1/2, 1/2]. E.g. nu = 1: im = 0.939, whose representative is
    // -0.061, so the root with positive principal Im is the one congruent to -im. Compare
    // the pair {s1, s2} with {re + i im, re - i im} as sets, modulo 1 in the imaginary part.
    auto mod1 = [](double d) { return std::abs(d - std::round(d)); };
    EXPECT_NEAR(r.s1.real(), re, 1e-8);
    EXPECT_NEAR(r.s2.real(), re, 1e-8);
    EXPECT_NEAR(r.s1.imag(), -r.s2.imag(), 1e-12);  // complex-conjugate pair
    EXPECT_LT(std::min(mod1(r.s1.imag() - im), mod1(r.s1.imag() + im)), 1e-8);
  }
  for (double mu : {0.0, 0.3, 0.6}) {
    for (double nu2 : {1.0, 1.21}) {
      const auto r1 = rigid_flap_floquet(kGamma, nu2, mu, 4000);
      const auto r2 = rigid_flap_floquet(kGamma, nu2, mu, 8000);
      EXPECT_LT(std::abs(r1.s1.real() - r2.s1.real()), 1e-10);
      EXPECT_LT(std::abs(r1.s2.real() - r2.s2.real()), 1e-10);
      // Liouville: Re s1 + Re s2 = -gamma/8 exactly.
      EXPECT_NEAR(r1.s1.real() + r1.s2.real(), -kGamma / 8.0, 1e-10);
    }
  }
  for (double nu2 : {1.0, 1.21}) {
    const auto r = rigid_flap_floquet(kGamma, nu2, kMu);
    std::printf("  Floquet gamma=5.5 nu=%.2f mu=0.3: s1=%.10f%+.10fi  s2=%.10f%+.10fi\n", std::sqrt(nu2),
                r.s1.real(), r.s1.imag(), r.s2.real(), r.s2.imag());
  }
}

// ======================================================================================
// Aerodynamic options: reverse flow (|u_T|) and pitch-rate (three-quarter-chord) lift.
// ======================================================================================

AeroOptions rev_opt(double chord = 0.0) {
  AeroOptions o;
  o.reverse_flow_abs = true;
  o.chord = chord;
  return o;
}

void expect_solution_near(const RigidFlapSolution& a, const RigidFlapSolution& b, double tol) {
  EXPECT_NEAR(a.beta0, b.beta0, tol);
  EXPECT_NEAR(a.beta1c, b.beta1c, tol);
  EXPECT_NEAR(a.beta1s, b.beta1s, tol);
  EXPECT_NEAR(a.CT_over_sigma, b.CT_over_sigma, tol);
}

// The 8-point Gauss rule integrates x^k, k <= 15, exactly on an arbitrary interval.
TEST(ReferenceRigidFlapOptions, Gauss8IsExactToDegree15) {
  using rigid_flap_detail::gauss8;
  for (int k = 0; k <= 15; ++k) {
    const double lo = 0.13, hi = 0.91;
    const double got = gauss8([k](double x) { return std::pow(x, k); }, lo, hi);
    const double exact = (std::pow(hi, k + 1) - std::pow(lo, k + 1)) / (k + 1);
    EXPECT_NEAR(got, exact, 1e-15 * std::max(1.0, std::abs(exact))) << "k=" << k;
  }
}

// (a) Options at their defaults reproduce the old path bit for bit; forcing the strip
// quadrature (no reverse flow) reproduces the analytic coefficients, also with the chord term.
TEST(ReferenceRigidFlapOptions, DefaultsUnchanged) {
  const AeroOptions def{};
  for (double nu2 : {1.0, 1.21}) {
    for (double mu : {0.0, 0.3, 0.5}) {
      const auto old_path =
          rigid_flap_periodic_numeric(kGamma, nu2, mu, kLambda, kTheta0, 0.01, kTheta1s, kSigma);
      const auto with_def = rigid_flap_periodic_numeric(kGamma, nu2, mu, kLambda, kTheta0, 0.01, kTheta1s,
                                                        kSigma, 2 * kPi, 4000, def);
      EXPECT_EQ(old_path.beta0, with_def.beta0);
      EXPECT_EQ(old_path.beta1c, with_def.beta1c);
      EXPECT_EQ(old_path.beta1s, with_def.beta1s);
      EXPECT_EQ(old_path.CT_over_sigma, with_def.CT_over_sigma);
      const auto fo = rigid_flap_floquet(kGamma, nu2, mu);
      const auto fd = rigid_flap_floquet(kGamma, nu2, mu, 4000, def);
      EXPECT_EQ(fo.s1, fd.s1);
      EXPECT_EQ(fo.s2, fd.s2);
      const auto oo = rigid_flap_periodic_orbit(kGamma, nu2, mu, kLambda, kTheta0, 0.01, kTheta1s);
      const auto od = rigid_flap_periodic_orbit(kGamma, nu2, mu, kLambda, kTheta0, 0.01, kTheta1s, 4000, def);
      EXPECT_EQ(oo.beta, od.beta);
      EXPECT_EQ(oo.dbeta, od.dbeta);

      // Strip quadrature instead of the analytic forms: equal to round-off.
      AeroOptions quad;
      quad.strip_quadrature = true;
      const auto q = rigid_flap_periodic_numeric(kGamma, nu2, mu, kLambda, kTheta0, 0.01, kTheta1s, kSigma,
                                                 2 * kPi, 4000, quad);
      expect_solution_near(q, old_path, 1e-13);
      const auto fq = rigid_flap_floquet(kGamma, nu2, mu, 4000, quad);
      EXPECT_LT(std::abs(fq.s1 - fo.s1), 1e-12);
      EXPECT_LT(std::abs(fq.s2 - fo.s2), 1e-12);
      // Analytic pitch-rate terms (no reverse flow) == strip quadrature of u_P34.
      AeroOptions ch, chq;
      ch.chord = chq.chord = 0.055;
      chq.strip_quadrature = true;
      const auto a1 = rigid_flap_periodic_numeric(kGamma, nu2, mu, kLambda, kTheta0, 0.01, kTheta1s, kSigma,
                                                  2 * kPi, 4000, ch);
      const auto a2 = rigid_flap_periodic_numeric(kGamma, nu2, mu, kLambda, kTheta0, 0.01, kTheta1s, kSigma,
                                                  2 * kPi, 4000, chq);
      expect_solution_near(a1, a2, 1e-13);
      EXPECT_GT(std::abs(a1.beta1s - old_path.beta1s), 1e-4);
    }
  }
  for (double psi : {0.3, 4.0}) {
    EXPECT_EQ(flap_moment_strip(kGamma, kMu, kLambda, 0.1, psi, 0.05, -0.02),
              flap_moment_strip(kGamma, kMu, kLambda, 0.1, psi, 0.05, -0.02, 0.7, def));
  }
}

// The split Gauss strip integrals reproduce the hand-derived closed forms with reverse flow
// (header comment, valid for mu <= 1), including the chord term, and flap_moment_strip with
// options equals F - C beta' - (K - nu^2) beta from those closed forms.
TEST(ReferenceRigidFlapOptions, ReverseFlowStripMatchesClosedForms) {
  using rigid_flap_detail::Params;
  const double nu2 = 1.1, chord = 0.055;
  const double th0 = 0.1, th1c = 0.02, th1s = -0.05, lam = 0.04;
  for (double mu : {0.0, 0.3, 0.8, 1.0}) {
    const Params P{kGamma, nu2, mu, lam, th0, th1c, th1s, rev_opt(chord)};
    for (double psi : {0.0, 0.7, 2.1, 3.5, 3.9, 4.71238898, 5.5, 6.2}) {
      const double s = std::sin(psi), c = std::cos(psi);
      const double r = std::max(0.0, -mu * s);
      const double theta = th0 + th1c * c + th1s * s, thd = -th1c * s + th1s * c;
      const double lam34 = lam - 0.5 * chord * thd;
      const double C = 0.5 * kGamma * (0.25 + mu * s / 3.0 + std::pow(r, 4) / 6.0);
      const double K = nu2 + 0.5 * kGamma * mu * c * (1.0 / 3.0 + 0.5 * mu * s + std::pow(r, 3) / 3.0);
      const double F = 0.5 * kGamma *
                       (theta * (0.25 + 2.0 * mu * s / 3.0 + 0.5 * mu * mu * s * s - std::pow(r, 4) / 6.0) -
                        lam34 * (1.0 / 3.0 + 0.5 * mu * s + std::pow(r, 3) / 3.0));
      const auto k = P.coeffs(psi);
      EXPECT_NEAR(k.C, C, 1e-14) << "mu=" << mu << " psi=" << psi;
      EXPECT_NEAR(k.K, K, 1e-14) << "mu=" << mu << " psi=" << psi;
      EXPECT_NEAR(k.F, F, 1e-14) << "mu=" << mu << " psi=" << psi;
      const double beta = 0.07, dbeta = -0.03;
      const double T = theta * (1.0 / 3.0 + mu * s + mu * mu * s * s - 2.0 * std::pow(r, 3) / 3.0) -
                       (lam34 + mu * beta * c) * (0.5 + mu * s + r * r) -
                       dbeta * (1.0 / 3.0 + 0.5 * mu * s + std::pow(r, 3) / 3.0);
      EXPECT_NEAR(P.thrust_integrand(psi, beta, dbeta), T, 1e-14) << "mu=" << mu << " psi=" << psi;
      const double strip = flap_moment_strip(kGamma, mu, lam, theta, psi, beta, dbeta, thd, rev_opt(chord));
      EXPECT_NEAR(strip, F - C * dbeta - (K - nu2) * beta, 1e-14) << "mu=" << mu << " psi=" << psi;
    }
  }
}

// (b) In hover there is no reverse flow (u_T = x >= 0): |u_T| changes nothing.
TEST(ReferenceRigidFlapOptions, ReverseFlowAtHoverEqualsDefault) {
  for (double nu2 : {1.0, 1.21}) {
    for (double chord : {0.0, 0.055}) {
      AeroOptions fwd;
      fwd.chord = chord;
      const auto d = rigid_flap_periodic_numeric(kGamma, nu2, 0.0, kLambda, kTheta0, 0.02, kTheta1s, kSigma,
                                                 2 * kPi, 4000, fwd);
      const auto r = rigid_flap_periodic_numeric(kGamma, nu2, 0.0, kLambda, kTheta0, 0.02, kTheta1s, kSigma,
                                                 2 * kPi, 4000, rev_opt(chord));
      expect_solution_near(r, d, 1e-13);
    }
    const auto fd = rigid_flap_floquet(kGamma, nu2, 0.0);
    const auto fr = rigid_flap_floquet(kGamma, nu2, 0.0, 4000, rev_opt());
    EXPECT_LT(std::abs(fr.s1 - fd.s1), 1e-12);
    EXPECT_LT(std::abs(fr.s2 - fd.s2), 1e-12);
  }
}

// (c) Thrust loss from reverse flow at the reference case (nu = 1, chord 0).
// Hand estimate: at a fixed flap motion beta(psi) the |u_T| model differs from the default
// only on 0 < x < x* = -mu sin psi, where its integrand is the default one with the opposite
// sign, so
//   Delta C_T/sigma|_beta = -(a/2) * 2 * < int_0^{x*} (theta u_T - u_P) u_T dx >_psi    (< 0:
//   both theta u_T^2 and -u_P u_T = lambda |u_T| are positive there).
// Between the two periodic solutions beta changes too; the default average depends on beta
// only through -mu^2 beta2s/4, hence
//   C_T,rev - C_T,def = Delta C_T/sigma|_{beta_rev} - (a/2)(mu^2/4)(beta2s,rev - beta2s,def).
// The x-integral over the reverse-flow region is computed here by a fine midpoint rule (not
// the split Gauss of the reference), with beta, beta' from the reverse-flow orbit.
TEST(ReferenceRigidFlapOptions, ReverseFlowThrustLossMatchesHandEstimate) {
  const double nu2 = 1.0, a = 2 * kPi;
  const int steps = 4000;
  const auto def =
      rigid_flap_periodic_numeric(kGamma, nu2, kMu, kLambda, kTheta0, kTheta1c, kTheta1s, kSigma);
  const auto rev = rigid_flap_periodic_numeric(kGamma, nu2, kMu, kLambda, kTheta0, kTheta1c, kTheta1s, kSigma,
                                               a, steps, rev_opt());
  const auto orb_def =
      rigid_flap_periodic_orbit(kGamma, nu2, kMu, kLambda, kTheta0, kTheta1c, kTheta1s, steps);
  const auto orb_rev =
      rigid_flap_periodic_orbit(kGamma, nu2, kMu, kLambda, kTheta0, kTheta1c, kTheta1s, steps, rev_opt());

  const int nx = 2000;
  double rev_region = 0.0, default_avg_on_rev = 0.0;
  for (int i = 0; i < steps; ++i) {
    const double psi = 2 * kPi * i / steps, s = std::sin(psi), c = std::cos(psi);
    const double theta = kTheta0 + kTheta1c * c + kTheta1s * s;
    const double beta = orb_rev.beta[i], dbeta = orb_rev.dbeta[i];
    // default (u_T) integrand, analytic in x, on the reverse-flow orbit
    default_avg_on_rev += theta * (1.0 / 3.0 + kMu * s + kMu * kMu * s * s) - kLambda * (0.5 + kMu * s) -
                          dbeta * (1.0 / 3.0 + 0.5 * kMu * s) - kMu * beta * c * (0.5 + kMu * s);
    const double xs = -kMu * s;
    if (xs <= 0.0) continue;
    const double h = xs / nx;
    double acc = 0.0;
    for (int j = 0; j < nx; ++j) {
      const double x = (j + 0.5) * h;
      const double uT = x + kMu * s;
      const double uP = kLambda + x * dbeta + kMu * beta * c;
      acc += (theta * uT - uP) * uT;
    }
    rev_region += acc * h;
  }
  rev_region /= steps;
  default_avg_on_rev /= steps;
  const double dCT_fixed_beta = -(a / 2.0) * 2.0 * rev_region;
  const double b2s_def = orb_def.fourier(2, false), b2s_rev = orb_rev.fourier(2, false);
  const double beta2s_term = -(a / 2.0) * (kMu * kMu / 4.0) * (b2s_rev - b2s_def);
  const double dCT = rev.CT_over_sigma - def.CT_over_sigma;

  std::printf("  reverse flow, mu=0.3: CT/sigma default=%.10f rev=%.10f  Delta=%.10e\n", def.CT_over_sigma,
              rev.CT_over_sigma, dCT);
  std::printf("  hand estimate (fixed beta_rev) = %.10e, beta2s term = %.3e (beta2s def=%.6e rev=%.6e)\n",
              dCT_fixed_beta, beta2s_term, b2s_def, b2s_rev);
  print("default, mu=0.3", def);
  print("reverse flow |u_T|", rev);

  EXPECT_LT(rev.CT_over_sigma, def.CT_over_sigma);
  EXPECT_LT(dCT_fixed_beta, 0.0);
  // at fixed beta: exactly the sign flip over the reverse-flow region
  EXPECT_NEAR(rev.CT_over_sigma - (a / 2.0) * default_avg_on_rev, dCT_fixed_beta,
              1e-6 * std::abs(dCT_fixed_beta));
  // between the periodic solutions: plus the (small) change of the beta2s term
  EXPECT_NEAR(dCT, dCT_fixed_beta + beta2s_term, 1e-6 * std::abs(dCT));
  EXPECT_LT(std::abs(beta2s_term), 0.01 * std::abs(dCT));
}

// Floquet with reverse flow: step convergence and the modified Liouville identity
// Re s1 + Re s2 = -<C> = -gamma/8 - gamma mu^4/64 (mu <= 1).
TEST(ReferenceRigidFlapOptions, ReverseFlowFloquet) {
  for (double mu : {0.3, 0.6, 1.0}) {
    for (double nu2 : {1.0, 1.21}) {
      const auto r1 = rigid_flap_floquet(kGamma, nu2, mu, 4000, rev_opt());
      const auto r2 = rigid_flap_floquet(kGamma, nu2, mu, 8000, rev_opt());
      EXPECT_LT(std::abs(r1.s1 - r2.s1), 1e-10) << "mu=" << mu;
      EXPECT_LT(std::abs(r1.s2 - r2.s2), 1e-10) << "mu=" << mu;
      const double mu4 = std::pow(mu, 4);
      EXPECT_NEAR(r1.s1.real() + r1.s2.real(), -kGamma / 8.0 - kGamma * mu4 / 64.0, 1e-10) << "mu=" << mu;
      // the chord option does not enter the homogeneous equation
      const auto rc = rigid_flap_floquet(kGamma, nu2, mu, 4000, rev_opt(0.055));
      EXPECT_EQ(rc.s1, r1.s1);
      EXPECT_EQ(rc.s2, r1.s2);
    }
  }
  for (double nu : {1.0, 1.1}) {
    const auto d = rigid_flap_floquet(kGamma, nu * nu, kMu);
    const auto r = rigid_flap_floquet(kGamma, nu * nu, kMu, 4000, rev_opt());
    std::printf("  Floquet gamma=5.5 nu=%.2f mu=0.3 reverse flow: s1=%.10f%+.10fi  s2=%.10f%+.10fi\n", nu,
                r.s1.real(), r.s1.imag(), r.s2.real(), r.s2.imag());
    std::printf("                               default     : s1=%.10f%+.10fi  s2=%.10f%+.10fi\n",
                d.s1.real(), d.s1.imag(), d.s2.real(), d.s2.imag());
  }
}

// (d) Pitch-rate lift (chord 0.055) with reverse flow at the reference case; the shooting
// result is periodic, and brute-force time marching from rest reaches the same orbit.
TEST(ReferenceRigidFlapOptions, PitchRateLift) {
  using namespace rotoropt_ref::rigid_flap_detail;
  const double nu2 = 1.0, chord = 0.055;
  const int steps = 4000;
  const auto r0 = rigid_flap_periodic_numeric(kGamma, nu2, kMu, kLambda, kTheta0, kTheta1c, kTheta1s, kSigma,
                                              2 * kPi, steps, rev_opt(0.0));
  const auto rc = rigid_flap_periodic_numeric(kGamma, nu2, kMu, kLambda, kTheta0, kTheta1c, kTheta1s, kSigma,
                                              2 * kPi, steps, rev_opt(chord));
  const auto conv =
      rigid_flap_reference_rotoropt(kGamma, nu2, kMu, kLambda, kTheta0, kTheta1c, kTheta1s, chord);
  print("rev, chord 0", r0);
  print("rev, chord 0.055", rc);
  std::printf("  pitch-rate lift: d beta0=%.3e d beta1c=%.3e d beta1s=%.3e (%.2f%%) d CT/sigma=%.3e\n",
              rc.beta0 - r0.beta0, rc.beta1c - r0.beta1c, rc.beta1s - r0.beta1s,
              100.0 * (rc.beta1s - r0.beta1s) / std::abs(r0.beta1s), rc.CT_over_sigma - r0.CT_over_sigma);
  EXPECT_GT(std::abs(rc.beta1s - r0.beta1s), 1e-4);
  EXPECT_EQ(conv.beta0, rc.beta0);
  EXPECT_EQ(conv.beta1c, rc.beta1c);
  EXPECT_EQ(conv.beta1s, rc.beta1s);
  EXPECT_EQ(conv.CT_over_sigma, rc.CT_over_sigma);

  const Params P{kGamma, nu2, kMu, kLambda, kTheta0, kTheta1c, kTheta1s, rev_opt(chord)};
  const auto orb = rigid_flap_periodic_orbit(kGamma, nu2, kMu, kLambda, kTheta0, kTheta1c, kTheta1s, steps,
                                             rev_opt(chord));
  const Vec2 y1 = propagate(P, {orb.beta[0], orb.dbeta[0]}, 1.0, steps);
  EXPECT_NEAR(y1[0], orb.beta[0], 1e-10);
  EXPECT_NEAR(y1[1], orb.dbeta[0], 1e-10);

  int rev = 0;
  const Vec2 y = march_to_periodic(P, steps, rev);
  EXPECT_LT(rev, 200);
  EXPECT_NEAR(y[0], orb.beta[0], 1e-12);
  EXPECT_NEAR(y[1], orb.dbeta[0], 1e-12);

  // step convergence of the reverse-flow shooting (kinks of the coefficients at psi = 0, pi)
  const auto rc2 = rigid_flap_periodic_numeric(kGamma, nu2, kMu, kLambda, kTheta0, kTheta1c, kTheta1s, kSigma,
                                               2 * kPi, 8000, rev_opt(chord));
  expect_solution_near(rc, rc2, 1e-11);
}

}  // namespace
