// The step-choosing gradient checker (sensitivity/gradient_check.hpp) on closed-form functions whose
// gradients are known exactly, with and without a deterministic round-off-like noise.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <stdexcept>

#include "rotoropt/sensitivity/gradient_check.hpp"

namespace {

using rotoropt::sensitivity::check_gradient;
using rotoropt::sensitivity::GradientCheckOptions;

// A deterministic pseudo-random number in [−1, 1) for the point x (and the function index i): the same
// point always gives the same value, as an eigen-solver's round-off does, but neighbouring points give
// uncorrelated ones (splitmix64 of the bits of x).
double hash_noise(const Eigen::VectorXd& x, int i) {
  std::uint64_t h = 0x9e3779b97f4a7c15ULL * static_cast<std::uint64_t>(i + 1);
  for (Eigen::Index j = 0; j < x.size(); ++j) {
    std::uint64_t bits = 0;
    std::memcpy(&bits, &x[j], sizeof bits);
    h ^= bits + 0x9e3779b97f4a7c15ULL + (h << 6) + (h >> 2);
    h += 0x9e3779b97f4a7c15ULL;
    h = (h ^ (h >> 30)) * 0xbf58476d1ce4e5b9ULL;
    h = (h ^ (h >> 27)) * 0x94d049bb133111ebULL;
    h ^= h >> 31;
  }
  return static_cast<double>(h >> 11) * 0x1.0p-52 - 1.0;
}

// f0 = x0³ + 2 x0 x1 − x2², f1 = exp(x0) sin(x1) + x2, f2 = x1⁴ / 4 (exactly independent of x0, x2).
Eigen::VectorXd smooth(const Eigen::VectorXd& x) {
  Eigen::VectorXd f(3);
  f << x[0] * x[0] * x[0] + 2.0 * x[0] * x[1] - x[2] * x[2], std::exp(x[0]) * std::sin(x[1]) + x[2],
      0.25 * std::pow(x[1], 4);
  return f;
}

Eigen::MatrixXd smooth_gradient(const Eigen::VectorXd& x) {
  Eigen::MatrixXd g(3, 3);
  g << 3.0 * x[0] * x[0] + 2.0 * x[1], 2.0 * x[0], -2.0 * x[2],  //
      std::exp(x[0]) * std::sin(x[1]), std::exp(x[0]) * std::cos(x[1]), 1.0, 0.0, std::pow(x[1], 3), 0.0;
  return g;
}

Eigen::VectorXd point() {
  return (Eigen::VectorXd(3) << 0.7, -1.3, 0.4).finished();
}
Eigen::VectorXd unit_scale() {
  return Eigen::VectorXd::Ones(3);
}

constexpr double kNoise = 1e-12;

// smooth(x) plus a noise of amplitude kNoise; `seed` picks one of many uncorrelated noises.
Eigen::VectorXd noisy_seeded(const Eigen::VectorXd& x, int seed) {
  Eigen::VectorXd f = smooth(x);
  for (int i = 0; i < 3; ++i) f[i] += kNoise * hash_noise(x, i + 3 * seed);
  return f;
}

Eigen::VectorXd noisy(const Eigen::VectorXd& x) {
  return noisy_seeded(x, 0);
}

TEST(GradientCheck, ClosedFormGradientsPass) {
  const Eigen::VectorXd x = point();
  const Eigen::MatrixXd g = smooth_gradient(x);
  const auto c = check_gradient(smooth, x, unit_scale(), g);
  EXPECT_TRUE(c.ok()) << "error\n" << c.error;
  // The adaptive mode stops once the extrapolations agree to a tenth of the tolerance; the full ladder
  // finds the best step and is close to exact.
  EXPECT_LT(c.error.maxCoeff(), 1e-5);
  GradientCheckOptions full;
  full.adaptive = false;
  const auto best = check_gradient(smooth, x, unit_scale(), g, full);
  EXPECT_TRUE(best.ok());
  EXPECT_LT(((best.difference - g).cwiseAbs()).maxCoeff(), 1e-11) << best.difference - g;
  // Each reported noise covers the actual error of its difference (the noise is an honest bound).
  for (const auto* r : {&c, &best})
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) EXPECT_LE(std::abs(r->difference(i, j) - g(i, j)), r->noise(i, j) + 1e-15);
}

TEST(GradientCheck, ScaledVariables) {
  // x1 lives on a scale 1000 times larger: steps follow the scale, the check still passes.
  const auto f = [](const Eigen::VectorXd& y) {
    return Eigen::VectorXd((Eigen::VectorXd(1) << std::sin(y[0]) * std::exp(y[1] / 1000.0)).finished());
  };
  const Eigen::VectorXd y = (Eigen::VectorXd(2) << 0.3, 500.0).finished();
  Eigen::MatrixXd g(1, 2);
  g << std::cos(y[0]) * std::exp(0.5), std::sin(y[0]) * std::exp(0.5) / 1000.0;
  const Eigen::VectorXd scale = (Eigen::VectorXd(2) << 1.0, 1000.0).finished();
  const auto c = check_gradient(f, y, scale, g);
  EXPECT_TRUE(c.ok()) << c.error;
  EXPECT_GT(c.step(0, 1), 1.0);  // in the variable's units
  EXPECT_LT(c.error.maxCoeff(), 1e-8);
}

TEST(GradientCheck, NoisyFunctionPrefersTheLargerStepsAndReportsItsNoise) {
  const Eigen::VectorXd x = point();
  const Eigen::MatrixXd g = smooth_gradient(x);
  GradientCheckOptions full;
  full.adaptive = false;
  const auto clean = check_gradient(smooth, x, unit_scale(), g, full);
  EXPECT_LT(clean.step(1, 0), full.steps[0]);  // exp(x0) sin(x1) has a truncation error to balance
  // Fifty different noises, so that the noise bound is not a lucky draw.
  int uncovered = 0, balanced = 0, larger = 0;
  for (int seed = 0; seed < 50; ++seed) {
    const auto f = [seed](const Eigen::VectorXd& y) { return noisy_seeded(y, seed); };
    const auto c = check_gradient(f, x, unit_scale(), g, full);
    EXPECT_TRUE(c.ok()) << seed << "\nerror\n" << c.error << "\nnoise\n" << c.noise;
    // The plain central quotient at the smallest step carries noise of about 1e-12 / 3e-5 = 3e-8; the
    // chosen estimate is far better than that.
    EXPECT_LT((c.difference - g).cwiseAbs().maxCoeff(), 3e-9) << seed;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) {
        if (g(i, j) == 0.0) continue;  // the noise alone: any step is as good
        // With noise the chosen step is larger than without: round-off drowns the small steps. (The
        // polynomials' extrapolations are exact at every step: the largest is taken without noise.)
        if (clean.step(i, j) < full.steps[0]) {
          EXPECT_GE(c.step(i, j), clean.step(i, j)) << seed << ": " << i << ", " << j;
          ++balanced;
          if (c.step(i, j) > clean.step(i, j)) ++larger;
        }
        EXPECT_GE(c.step(i, j), 1e-3) << seed << ": " << i << ", " << j;
        // The reported noise is of the order of the noise of f divided by the step (above it: the
        // noise of the quotient at the finer step of the pair, the Richardson weights and a safety
        // factor of 4 sit on it), and covers the actual error of the estimate.
        const double quotient_noise = kNoise / c.step(i, j);
        EXPECT_GT(c.noise(i, j), quotient_noise) << seed << ": " << i << ", " << j;
        EXPECT_LT(c.noise(i, j), 300.0 * quotient_noise) << seed << ": " << i << ", " << j;
        if (std::abs(c.difference(i, j) - g(i, j)) > c.noise(i, j)) ++uncovered;
      }
    // The adaptive mode reaches the same verdict.
    EXPECT_TRUE(check_gradient(f, x, unit_scale(), g).ok()) << seed;
  }
  // The noise is a statistical bound: it may fall below the actual error in a few of 300 entries.
  EXPECT_LE(uncovered, 3);
  // Where the clean function balanced truncation against round-off below the largest step, the noisy
  // one takes a larger step in most draws (an equal one in the others).
  EXPECT_GT(larger, balanced * 8 / 10) << larger << " of " << balanced;
}

TEST(GradientCheck, TinyEntryDrownedByRoundOffPassesOnItsNoise) {
  // The motivating case: ω_1F against a torsion scale on an articulated blade, an exact derivative of
  // 9e-9 under an eigen-solution round-off of 1e-9 (the central difference is 1e-5 at a step 1e-4).
  // Beside it a function of strong curvature, best at the small steps.
  const auto f = [](const Eigen::VectorXd& y) {
    Eigen::VectorXd v(2);
    v << std::sin(y[0]) + 9e-9 * y[1] + 1e-9 * hash_noise(y, 0), std::exp(10.0 * y[1]) + std::cos(y[0]);
    return v;
  };
  const Eigen::VectorXd y = (Eigen::VectorXd(2) << 0.2, 0.1).finished();
  Eigen::MatrixXd g(2, 2);
  g << std::cos(0.2), 9e-9, -std::sin(0.2), 10.0 * std::exp(1.0);
  const auto c = check_gradient(f, y, Eigen::VectorXd::Ones(2), g);
  EXPECT_TRUE(c.ok()) << "error\n" << c.error << "\nnoise\n" << c.noise << "\nstep\n" << c.step;
  std::printf("tiny entry: difference %.2e, noise %.2e, step %.0e; curved: step %.0e, error %.1e\n",
              c.difference(0, 1), c.noise(0, 1), c.step(0, 1), c.step(1, 1), c.error(1, 1));
  EXPECT_GE(c.step(0, 1), 1e-2);  // the large steps for the noisy entry
  EXPECT_LE(c.step(1, 1), 3e-3);  // the small ones for the curved function
  EXPECT_LT(c.error(1, 1), 1e-8);
  // Its noise is honest: about 1e-9 / 1e-2, and above the actual error.
  EXPECT_GT(c.noise(0, 1), 1e-8);
  EXPECT_LT(c.noise(0, 1), 1e-5);
  EXPECT_LE(std::abs(c.difference(0, 1) - 9e-9), c.noise(0, 1));
  // A wrong derivative there (10 times the truth, still below the noise of a step of 1e-4) is not
  // distinguishable; one of 1e-5 of the function's largest entry, far above the noise, fails.
  Eigen::MatrixXd wrong = g;
  wrong(0, 1) = 1e-5;
  const auto w = check_gradient(f, y, Eigen::VectorXd::Ones(2), wrong);
  EXPECT_TRUE(w.failed(0, 1)) << w.noise(0, 1);
  EXPECT_EQ(w.failed.count(), 1);
}

TEST(GradientCheck, PerturbedGradientFails) {
  const Eigen::VectorXd x = point();
  const Eigen::MatrixXd g = smooth_gradient(x);
  for (int i = 0; i < 3; ++i) {
    Eigen::Index jmax = 0;
    const double largest = g.row(i).cwiseAbs().maxCoeff(&jmax);
    for (int j = 0; j < 3; ++j) {
      Eigen::MatrixXd wrong = g;
      wrong(i, j) += 1e-3 * largest;
      for (const auto& f : {&smooth, &noisy}) {
        const auto c = check_gradient(f, x, unit_scale(), wrong);
        EXPECT_FALSE(c.ok()) << i << ", " << j;
        EXPECT_TRUE(c.failed(i, j)) << i << ", " << j << ": error " << c.error(i, j) << " noise "
                                    << c.noise(i, j);
        EXPECT_EQ(c.failed.count(), 1) << i << ", " << j;
      }
    }
  }
}

TEST(GradientCheck, ExactlyZeroInOneVariablePasses) {
  const Eigen::VectorXd x = point();
  const auto c = check_gradient(smooth, x, unit_scale(), smooth_gradient(x));
  EXPECT_TRUE(c.ok());
  EXPECT_EQ(c.difference(2, 0), 0.0);
  EXPECT_EQ(c.difference(2, 2), 0.0);
  EXPECT_EQ(c.error(2, 0), 0.0);
  // A function independent of every variable, with a zero gradient row, passes too.
  const auto constant = [](const Eigen::VectorXd&) { return Eigen::VectorXd::Constant(1, 3.0); };
  EXPECT_TRUE(check_gradient(constant, x, unit_scale(), Eigen::MatrixXd::Zero(1, 3)).ok());
  // But a nonzero claim for it fails.
  EXPECT_FALSE(check_gradient(constant, x, unit_scale(), Eigen::MatrixXd::Constant(1, 3, 1e-3)).ok());
}

TEST(GradientCheck, MismatchedSizesThrow) {
  const Eigen::VectorXd x = point();
  const Eigen::MatrixXd g = smooth_gradient(x);
  EXPECT_THROW(check_gradient(smooth, x, Eigen::VectorXd::Ones(2), g), std::invalid_argument);
  EXPECT_THROW(check_gradient(smooth, x, unit_scale(), g.leftCols(2)), std::invalid_argument);
  EXPECT_THROW(check_gradient(smooth, x, unit_scale(), g.topRows(2)), std::invalid_argument);  // f has 3 rows
  GradientCheckOptions o;
  o.steps = {};
  EXPECT_THROW(check_gradient(smooth, x, unit_scale(), g, o), std::invalid_argument);
  o.steps = {1e-3, 1e-2};
  EXPECT_THROW(check_gradient(smooth, x, unit_scale(), g, o), std::invalid_argument);
  o.steps = {1e-2, 1e-2};
  EXPECT_THROW(check_gradient(smooth, x, unit_scale(), g, o), std::invalid_argument);
  EXPECT_THROW(check_gradient(smooth, x, Eigen::VectorXd::Zero(3), g), std::invalid_argument);
  o = {};
  o.variable_names = {"a", "b"};
  EXPECT_THROW(check_gradient(smooth, x, unit_scale(), g, o), std::invalid_argument);
  o = {};
  o.absolute_floor = Eigen::VectorXd::Ones(2);  // three functions
  EXPECT_THROW(check_gradient(smooth, x, unit_scale(), g, o), std::invalid_argument);
}

TEST(GradientCheck, NonFiniteValueThrowsNamingVariableAndStep) {
  // log(x1) is finite at x1 = 0.02 but not at 0.02 − 0.03.
  const auto f = [](const Eigen::VectorXd& y) {
    return Eigen::VectorXd((Eigen::VectorXd(1) << y[0] + std::log(y[1])).finished());
  };
  const Eigen::VectorXd y = (Eigen::VectorXd(2) << 1.0, 0.02).finished();
  Eigen::MatrixXd g(1, 2);
  g << 1.0, 50.0;
  GradientCheckOptions o;
  o.variable_names = {"m_ns[0]", "GJ_scale[2]"};
  try {
    check_gradient(f, y, Eigen::VectorXd::Ones(2), g, o);
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("GJ_scale[2]"), std::string::npos) << what;
    EXPECT_NE(what.find("-0.03"), std::string::npos) << what;
  }
  // An exception of f itself is passed on unchanged.
  const auto throwing = [](const Eigen::VectorXd&) -> Eigen::VectorXd {
    throw std::runtime_error("no trim");
  };
  EXPECT_THROW(check_gradient(throwing, y, Eigen::VectorXd::Ones(2), g), std::runtime_error);
}

TEST(GradientCheck, AdaptiveIsCheaperThanTheFullLadder) {
  const Eigen::VectorXd x = point();
  const Eigen::MatrixXd g = smooth_gradient(x);
  GradientCheckOptions full;
  full.adaptive = false;
  const auto all = check_gradient(smooth, x, unit_scale(), g, full);
  const auto fast = check_gradient(smooth, x, unit_scale(), g);
  EXPECT_EQ(all.evaluations, 2 * 3 * static_cast<int>(full.steps.size()));
  EXPECT_LT(fast.evaluations, all.evaluations);
  EXPECT_TRUE(fast.ok());
  EXPECT_LT(fast.error.maxCoeff(), 1e-7);
}

}  // namespace
