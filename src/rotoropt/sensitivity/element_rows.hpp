// The rows of an element's free local DOFs in a (free DOFs × columns) matrix, for the structure
// stage's sensitivities (direct and adjoint).
#pragma once

#include <Eigen/Core>
#include <array>

#include "rotoropt/structure/blade_structure.hpp"

namespace rotoropt::sensitivity {

// out.row(a) = X.row(dofs[a]) for the free local DOFs, zero where constrained (dofs[a] < 0).
inline Eigen::Matrix<double, structure::kElementDofs, Eigen::Dynamic> element_rows(
    const Eigen::MatrixXd& X, const std::array<int, structure::kElementDofs>& dofs) {
  Eigen::Matrix<double, structure::kElementDofs, Eigen::Dynamic> out =
      Eigen::MatrixXd::Zero(structure::kElementDofs, X.cols());
  if (X.cols() == 0) return out;  // no columns: X.row() of an empty matrix would offset a null pointer
  for (int a = 0; a < structure::kElementDofs; ++a)
    if (dofs[a] >= 0) out.row(a) = X.row(dofs[a]);
  return out;
}

}  // namespace rotoropt::sensitivity
