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
  Vec2 y{0.0, 0.0}, yprev{1.0, 1.0};
  int rev = 0;
  while (rev < 200 && (std::abs(y[0] - yprev[0]) > 1e-14 || std::abs(y[1] - yprev[1]) > 1e-14)) {
    yprev = y;
    y = propagate(P, y, 1.0, steps);
    ++rev;
  }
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

}  // namespace
