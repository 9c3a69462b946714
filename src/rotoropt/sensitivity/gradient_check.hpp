// A gradient checker in the manner of Ceres's GradientChecker and numdifftools: each analytical entry
// ∂f_i/∂x_j is compared with central differences of the same computed function at a step chosen per
// function and per variable (docs/sensitivity.md, "Checking a gradient"). For each variable the function
// is evaluated at x ± h_k e_j on a geometric ladder of steps h_k = scale_j × steps[k]; per function the
// central quotients D(h_k) and their Richardson extrapolations
//   E_k = (r² D(h_{k+1}) − D(h_k)) / (r² − 1),  r = h_k / h_{k+1},
// are formed, and the estimate that changes least against its neighbouring rungs is taken. The noise of
// an entry is that change (truncation and round-off together) plus the round-off of f itself, and an
// entry fails only when the analytical value disagrees with the chosen estimate by more than
// tolerance × max(|analytic|, |difference|, floor_i) and by more than the estimated noise.
#pragma once

#include <Eigen/Core>
#include <functional>
#include <string>
#include <vector>

namespace rotoropt::sensitivity {

struct GradientCheckOptions {
  // Relative agreement asked for (the --check tolerance), of max(|analytic|, |difference|, floor_i).
  double tolerance = 1e-4;
  // Relative steps tried, largest first (each multiplied by the variable's scale); strictly decreasing,
  // positive. Three or more give a noise estimate from neighbouring rungs.
  std::vector<double> steps = {3e-2, 1e-2, 3e-3, 1e-3, 3e-4, 1e-4, 3e-5};
  // Entries smaller than this fraction of their function's largest analytical gradient entry are
  // compared absolutely against floor_i = floor × (that largest entry).
  double floor = 1e-6;
  // Optional absolute floor per function (empty: none), for functions whose entries are to be judged
  // against a scale of their own, e.g. the entries of one matrix against that matrix's largest:
  // floor_i = max(floor × largest entry, absolute_floor[i]).
  Eigen::VectorXd absolute_floor;
  // Stop descending the ladder for a variable once every function's extrapolated estimate has settled
  // (two neighbouring rungs agree within tolerance / 10 of max(|estimate|, floor_i)): fewer analyses on
  // smooth functions.
  bool adaptive = true;
  // Names of the variables for the messages (optional; "x[j]" when empty).
  std::vector<std::string> variable_names;
};

struct GradientCheck {
  Eigen::MatrixXd analytic;    // functions × variables, as given
  Eigen::MatrixXd difference;  // the chosen (extrapolated) central difference
  Eigen::MatrixXd step;        // the larger step h_k of the chosen pair (absolute, in the variable's units)
  Eigen::MatrixXd noise;       // the estimated uncertainty of `difference`
  Eigen::MatrixXd error;       // |analytic − difference| / max(|analytic|, |difference|, floor_i)
  Eigen::Matrix<bool, Eigen::Dynamic, Eigen::Dynamic> failed;  // beyond tolerance and beyond the noise
  int evaluations = 0;                                         // calls of f
  bool ok() const { return !failed.any(); }
};

// f(x) returns the function values, in the order of the analytic rows; it may throw, which is passed on.
// scale: per-variable step scale (DesignSpace::scale), positive. std::invalid_argument on mismatched
// sizes (including an f whose length differs from analytic.rows()), an empty or non-decreasing step
// ladder, a non-positive scale or tolerance, or a non-finite value of f (naming the variable and step).
GradientCheck check_gradient(const std::function<Eigen::VectorXd(const Eigen::VectorXd&)>& f,
                             const Eigen::VectorXd& x, const Eigen::VectorXd& scale,
                             const Eigen::MatrixXd& analytic, const GradientCheckOptions& options = {});

}  // namespace rotoropt::sensitivity
