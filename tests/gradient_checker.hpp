// The tests' gradient checker: a GoogleTest assertion over sensitivity::check_gradient.
//
// The step is chosen once, here, for every test that uses it, and not by hand in each: for every
// variable j the function is differenced centrally at x ± h_k e_j on the ladder
// h_k = scale_j × {3e-2, 1e-2, 3e-3, 1e-3, 3e-4, 1e-4, 3e-5}, neighbouring rungs are combined by
// Richardson extrapolation (which removes the h² error of the central quotient), and for every function
// the extrapolation that changes least down the ladder is taken, with that change (and the round-off of
// f, estimated from the rungs where it dominates) as its noise. An entry fails only when it disagrees
// with the chosen difference by more than `tolerance` of max(|analytic|, |difference|, floor × the
// function's largest entry) and by more than that noise (docs/sensitivity.md, "Checking a gradient").
// The adaptive mode stops descending once every function has settled; pass options with
// adaptive = false to take the whole ladder.
//
//   EXPECT_GRADIENT_MATCHES(f, x, scale, analytic, tolerance);
//   EXPECT_GRADIENT_MATCHES_WITH(f, x, scale, analytic, options);   // GradientCheckOptions
//
// f: Eigen::VectorXd(const Eigen::VectorXd&), the functions in the order of analytic's rows.
#pragma once

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <algorithm>
#include <cstdio>
#include <string>
#include <vector>

#include "rotoropt/sensitivity/gradient_check.hpp"

namespace rotoropt::test {

// The failing entries, worst first (at most `shown`), with the step and the noise of each.
inline std::string describe_failures(const sensitivity::GradientCheck& c,
                                     const sensitivity::GradientCheckOptions& options, int shown = 20) {
  struct Entry {
    Eigen::Index i, j;
    double error;
  };
  std::vector<Entry> failed;
  for (Eigen::Index j = 0; j < c.failed.cols(); ++j)
    for (Eigen::Index i = 0; i < c.failed.rows(); ++i)
      if (c.failed(i, j)) failed.push_back({i, j, c.error(i, j)});
  std::sort(failed.begin(), failed.end(), [](const Entry& a, const Entry& b) { return a.error > b.error; });
  std::string out = std::to_string(failed.size()) + " of " + std::to_string(c.failed.size()) +
                    " entries beyond tolerance " + std::to_string(options.tolerance) + " and the noise (" +
                    std::to_string(c.evaluations) + " evaluations):\n";
  char line[320];
  for (std::size_t k = 0; k < failed.size() && static_cast<int>(k) < shown; ++k) {
    const auto [i, j, e] = failed[k];
    const std::string var = static_cast<std::size_t>(j) < options.variable_names.size()
                                ? options.variable_names[static_cast<std::size_t>(j)]
                                : "x[" + std::to_string(j) + "]";
    std::snprintf(line, sizeof line,
                  "  f[%ld] / %s: analytic %.10e, difference %.10e, error %.2e, noise %.2e, step %.2e\n",
                  static_cast<long>(i), var.c_str(), c.analytic(i, j), c.difference(i, j), e, c.noise(i, j),
                  c.step(i, j));
    out += line;
  }
  return out;
}

template <class F>
::testing::AssertionResult gradient_matches(const F& f, const Eigen::VectorXd& x,
                                            const Eigen::VectorXd& scale, const Eigen::MatrixXd& analytic,
                                            const sensitivity::GradientCheckOptions& options) {
  const auto c = sensitivity::check_gradient(f, x, scale, analytic, options);
  if (c.ok()) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << describe_failures(c, options);
}

template <class F>
::testing::AssertionResult gradient_matches(const F& f, const Eigen::VectorXd& x,
                                            const Eigen::VectorXd& scale, const Eigen::MatrixXd& analytic,
                                            double tolerance) {
  sensitivity::GradientCheckOptions options;
  options.tolerance = tolerance;
  return gradient_matches(f, x, scale, analytic, options);
}

// The absolute floor of the entries of matrices stacked into one vector of functions (one block per
// matrix, in order): each block's entries judged against max(1, the block's largest analytic entry).
inline Eigen::VectorXd block_floor(const Eigen::MatrixXd& analytic, const std::vector<Eigen::Index>& sizes) {
  Eigen::VectorXd floor(analytic.rows());
  Eigen::Index start = 0;
  for (const Eigen::Index size : sizes) {
    floor.segment(start, size)
        .setConstant(std::max(1.0, analytic.middleRows(start, size).cwiseAbs().maxCoeff()));
    start += size;
  }
  return floor;
}

// The step scale of each variable: max(|x_j|, 1), as the hand-written differences of the tests had it.
inline Eigen::VectorXd unit_or_magnitude(const Eigen::VectorXd& x) {
  return x.cwiseAbs().cwiseMax(1.0);
}

}  // namespace rotoropt::test

#define EXPECT_GRADIENT_MATCHES(f, x, scale, analytic, tolerance) \
  EXPECT_TRUE(::rotoropt::test::gradient_matches((f), (x), (scale), (analytic), (tolerance)))
#define EXPECT_GRADIENT_MATCHES_WITH(f, x, scale, analytic, options) \
  EXPECT_TRUE(::rotoropt::test::gradient_matches((f), (x), (scale), (analytic), (options)))
