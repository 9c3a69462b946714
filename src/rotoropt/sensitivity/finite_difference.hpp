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
#include "rotoropt/sensitivity/design_point.hpp"
#include "rotoropt/sensitivity/function_id.hpp"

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

// The functions `ids` at free values x near the point `base`, as the finite differences take them: a
// design point of `problem` (a finite_difference_problem) warm-started from `warm` (pipeline::warm_start
// of base's analysis; from rest if the modal basis reorders within the step), without a tangent.
// ConvergenceError naming `variable` if a function is missing there (a root not identified).
Eigen::VectorXd perturbed_values(const pipeline::Problem& problem, const DesignPoint& base,
                                 const pipeline::WarmStart& warm, const Eigen::VectorXd& x,
                                 const std::vector<FunctionId>& ids, const std::string& variable);

// Forward (central = false) or central differences with step h_i = step × scale_i of free variable i,
// about the design point `base` (whose analysis kept its tangent). Rows follow `functions`. The
// perturbed points are design points of `problem` and converge to problem.settings.tolerance: pass a
// finite_difference_problem. For forward differences a baseline that does not meet it is re-converged
// first (one more analysis, warm-started from itself), so that `base` may be the case-tolerance point
// the direct method uses.
FiniteDifferenceResult finite_difference_gradient(const pipeline::Problem& problem, const DesignPoint& base,
                                                  const std::vector<FunctionId>& functions, bool central,
                                                  double step);

}  // namespace rotoropt::sensitivity
