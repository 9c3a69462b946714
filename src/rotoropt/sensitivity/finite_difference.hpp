// Whole-analysis finite differences of every function (docs/sensitivity.md): the fair baseline the
// paper compares its direct method with. Each perturbed analysis is warm-started from the converged
// baseline (states, controls, and the baseline tangent as the modified-Newton matrix).
#pragma once

#include <Eigen/Core>
#include <string>
#include <utility>
#include <vector>

#include "rotoropt/pipeline/analysis.hpp"
#include "rotoropt/section/design_space.hpp"

namespace rotoropt::sensitivity {

struct FiniteDifferenceResult {
  Eigen::MatrixXd gradient;  // functions × free variables
  int analyses = 0;
};

// The Newton tolerance of the analyses that finite differences take apart. The case's default, 1e-8,
// leaves a noise of order tolerance / step in each quotient (1e-2 of the 4/rev loads' gradients at a
// step of 1e-4 on the box beam); at 1e-12 it is below the truncation error, for about the same cost
// (the modified Newton iteration from the warm start contracts by a factor of order the step).
inline constexpr double kFiniteDifferenceTolerance = 1e-12;

// A copy of `problem` whose response tolerance is at most `tolerance`.
pipeline::Problem finite_difference_problem(const pipeline::Problem& problem,
                                            double tolerance = kFiniteDifferenceTolerance);

// Forward (central = false) or central differences with step h_i = step × scale_i of free variable i,
// about the baseline analysis `base` at free values x (run with keep_tangent). Rows follow `functions`.
// The perturbed analyses converge to problem.settings.tolerance: pass a finite_difference_problem. For
// forward differences a baseline that does not meet it is re-converged first (one more analysis,
// warm-started from itself), so that `base` may be the case-tolerance analysis the direct method uses.
FiniteDifferenceResult finite_difference_gradient(const pipeline::Problem& problem,
                                                  const section::DesignSpace& space, const Eigen::VectorXd& x,
                                                  const pipeline::Analysis& base,
                                                  const std::vector<std::string>& functions, bool central,
                                                  double step);

}  // namespace rotoropt::sensitivity
