// The sampled Floquet stage (docs/model.md, "Stability"): trigonometric interpolation against closed
// forms, and every root of the default stage (24 samples, 64 Magnus steps) against an independent
// reference computed here, the 128-step fourth-order Magnus propagation with M, C, K evaluated exactly at
// every Magnus point (the method of 0003f76).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>

#include "rotoropt/input/case_input.hpp"
#include "rotoropt/pipeline/analysis.hpp"
#include "rotoropt/stability/floquet.hpp"
#include "rotoropt/stability/periodic_interpolation.hpp"
#include "test_support.hpp"

using namespace rotoropt;

namespace {

// f(ψ) = Σ_{k<K} a_k cos kψ + b_k sin kψ with fixed pseudo-random coefficients.
double trig(int K, double psi) {
  double f = 0.3;
  for (int k = 1; k < K; ++k)
    f += std::sin(1.7 * k) / k * std::cos(k * psi) + std::cos(2.3 * k) / k * std::sin(k * psi);
  return f;
}

}  // namespace

// Exact for degree below N/2 (N even and odd), the samples reproduced, the weights summing to one.
TEST(PeriodicInterpolation, ExactForTrigonometricPolynomialsBelowHalfTheSamples) {
  for (int N : {8, 24, 25}) {
    const int K = (N + 1) / 2;  // degrees 0 … K−1 < N/2
    Eigen::VectorXd f(N);
    for (int i = 0; i < N; ++i) f[i] = trig(K, stability::sample_azimuth(N, i));
    for (double psi : {0.0, 0.123, 1.0, 2.5, 4.0, 6.2, 2 * std::numbers::pi, -0.4}) {
      const Eigen::VectorXd w = stability::periodic_interpolation_weights(N, psi);
      EXPECT_NEAR(w.sum(), 1.0, 1e-13) << N << " " << psi;
      EXPECT_NEAR(w.dot(f), trig(K, psi), 1e-12) << N << " " << psi;
    }
    for (int i = 0; i < N; ++i) {
      const Eigen::VectorXd w = stability::periodic_interpolation_weights(N, stability::sample_azimuth(N, i));
      EXPECT_NEAR(w[i], 1.0, 1e-14);
      EXPECT_NEAR(w.cwiseAbs().sum(), 1.0, 1e-13);
    }
  }
  // One degree too many is not reproduced (the test can fail).
  const int N = 8;
  Eigen::VectorXd f(N);
  for (int i = 0; i < N; ++i) f[i] = std::sin(5 * stability::sample_azimuth(N, i));
  EXPECT_GT(std::abs(stability::periodic_interpolation_weights(N, 0.3).dot(f) - std::sin(1.5)), 0.1);
}

namespace {

// Every root of the default stage within `tol` per rev of the 128-step exact-evaluation reference.
void check_against_exact_128(input::CaseInput c, double mu, const char* what, double tol = 1e-6) {
  c.flight->advance_ratio = mu;
  const pipeline::Analysis a = pipeline::run(c, {true, false});
  const stability::PerturbationModel pm(*a.blade, a.mesh, a.structure.modes, *a.response,
                                        c.analysis.stability_modes);
  const stability::FloquetResult f = stability::floquet_stability(pm, {c.analysis.stability_modes, 64, 24});
  ASSERT_EQ(f.samples.size(), 24u);
  ASSERT_EQ(f.steps, 64);
  const stability::FloquetResult ref = stability::floquet_roots(pm, stability::propagate(pm, 128));
  ASSERT_EQ(f.roots.size(), ref.roots.size());
  double worst = 0.0;
  for (std::size_t k = 0; k < f.roots.size(); ++k) {
    EXPECT_EQ(f.roots[k].label, ref.roots[k].label);
    const double da = std::abs(f.roots[k].real - ref.roots[k].real);
    const double dw = std::abs(f.roots[k].imag - ref.roots[k].imag);
    EXPECT_LT(da, tol) << what << " " << f.roots[k].label;
    EXPECT_LT(dw, tol) << what << " " << f.roots[k].label;
    worst = std::max({worst, da, dw});
  }
  std::printf("  %s mu %.2f: largest |d alpha|, |d omega| against 128 exact steps %.2e\n", what, mu, worst);
}

}  // namespace

TEST(FloquetSampling, BoxBeamWithinTolerance) {
  check_against_exact_128(input::read_case(test::source_path("cases/boxbeam.toml")), 0.3, "box beam");
}

TEST(FloquetSampling, GenericBladeHoverAndHighSpeedWithinTolerance) {
  const auto c = input::read_case(test::source_path("cases/generic.toml"));
  check_against_exact_128(c, 0.0, "generic");
  check_against_exact_128(c, 0.35, "generic");
}

TEST(FloquetSampling, ArticulatedBladeWithinTolerance) {
  const auto c = test::articulated_case();
  check_against_exact_128(c, 0.3, "articulated");
  check_against_exact_128(c, 0.4, "articulated");
}
