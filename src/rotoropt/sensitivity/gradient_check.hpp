// A gradient checker in the manner of Ceres's GradientChecker and numdifftools: each analytical entry
// ∂f_i/∂x_j is compared with central differences of the same computed function at a step chosen per
// function and per variable (docs/sensitivity.md, "Checking a gradient"). For each variable the function
// is evaluated at x ± h_k e_j on a geometric ladder of steps h_k = scale_j × steps[k]; per function the
// central quotients D(h_k) and their Richardson extrapolations are formed, and the step whose
// extrapolated estimate changes least between neighbouring rungs is taken. The noise of an entry is
// estimated from that spread (truncation and round-off together), and an entry fails only when the
// analytical value disagrees with the chosen difference by more than tolerance × max(|g|, floor) and by
// more than the estimated noise.
#pragma once

#include <Eigen/Core>
#include <functional>
#include <vector>

namespace rotoropt::sensitivity {

struct GradientCheckOptions {
  // Relative agreement asked for (the --check tolerance), of max(|analytic|, |difference|, floor_i).
  double tolerance = 1e-4;
  // Relative steps tried, largest first (each multiplied by the variable's scale).
  std::vector<double> steps = {3e-2, 1e-2, 3e-3, 1e-3, 3e-4, 1e-4, 3e-5};
  // Entries smaller than this fraction of their function's largest gradient entry are compared
  // absolutely against floor_i = floor × (that largest entry).
  double floor = 1e-6;
  // Stop descending the ladder for a variable once every function's extrapolated estimate has settled
  // (two neighbouring rungs agree within tolerance / 10): fewer analyses on smooth functions.
  bool adaptive = true;
};

struct GradientCheck {
  Eigen::MatrixXd analytic;    // functions × variables, as given
  Eigen::MatrixXd difference;  // the chosen (extrapolated) central difference
  Eigen::MatrixXd step;        // the step used (absolute, in the variable's units)
  Eigen::MatrixXd noise;       // the estimated uncertainty of `difference`
  Eigen::MatrixXd error;       // |analytic − difference| / max(|analytic|, |difference|, floor_i)
  Eigen::Matrix<bool, Eigen::Dynamic, Eigen::Dynamic> failed;  // beyond tolerance and beyond the noise
  int evaluations = 0;                                         // calls of f
  bool ok() const { return !failed.any(); }
};

// f(x) returns the function values, in the order of the analytic rows; it may throw, which is passed on.
// scale: per-variable step scale (DesignSpace::scale). std::invalid_argument on mismatched sizes, an
// empty or non-decreasing step ladder, or a non-finite value of f.
GradientCheck check_gradient(const std::function<Eigen::VectorXd(const Eigen::VectorXd&)>& f,
                             const Eigen::VectorXd& x, const Eigen::VectorXd& scale,
                             const Eigen::MatrixXd& analytic, const GradientCheckOptions& options = {});

}  // namespace rotoropt::sensitivity
