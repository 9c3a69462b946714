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

// Forward (central = false) or central differences with step h_i = step × scale_i of free variable i,
// about the baseline analysis `base` at free values x (run with keep_tangent). Rows follow `functions`.
FiniteDifferenceResult finite_difference_gradient(const pipeline::Problem& problem,
                                                  const section::DesignSpace& space, const Eigen::VectorXd& x,
                                                  const pipeline::Analysis& base,
                                                  const std::vector<std::string>& functions, bool central,
                                                  double step);

}  // namespace rotoropt::sensitivity
