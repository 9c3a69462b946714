// Linear assignment (Hungarian / Kuhn–Munkres): one-to-one matching of rows to columns at least total
// cost. Used to label coupled modes by their uncoupled parents and to follow Floquet roots.
#pragma once

#include <Eigen/Core>
#include <vector>

namespace rotoropt {

// cost is rows × cols with rows <= cols; returns the column assigned to each row. A non-finite cost
// throws ConvergenceError (callers check their own quantities first, to name the stage).
std::vector<int> solve_assignment(const Eigen::MatrixXd& cost);

}  // namespace rotoropt
