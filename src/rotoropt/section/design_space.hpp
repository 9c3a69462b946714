// The optimizer's free variables and their map onto the design vector D (section/design.hpp).
//
// The case's [design_variables] table (docs/input.md) frees some of the six per-element variables on
// some elements. The free vector x holds them element-major, in the order of D itself: element 1's
// free variables in the order of section::design_names, then element 2's, and so on; each is named as
// in design_names ("m_ns[3]", elements counted from 1 at the root). The entries of D that are not free
// keep their initial value (the case's [design] and [blade.boxbeam]). The map x -> D is a selection:
// D = D0 + P (x - x0) with P the 0/1 matrix that puts free entry i at D index `variables()[i].index`,
// so dF/dx = Pᵀ dF/dD (`free_gradient`).
//
// Contracts: a vector of the wrong size is a programming error (std::invalid_argument naming the
// sizes; the CLI exits 1). A selection that does not fit the case (e.g. elements named for another
// mesh after `--elements`) is bad input (InputError, exit 2).
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "rotoropt/input/case_input.hpp"
#include "rotoropt/section/design.hpp"

namespace rotoropt::section {

// One free design variable.
struct FreeVariable {
  int element = 0;  // 0-based (the name counts from 1)
  int which = 0;    // 0..5: which of the six per-element variables
  int index = 0;    // its place in D: kDesignPerElement * element + which
  std::string name;
  double lower = 0.0, upper = 0.0;  // side constraints
  // The optimizer's scale factor (docs/model.md §9, the paper's CONMIN scaling): 1.0 m_ns, 0.2 y_ns,
  // 0.1 y0, 0.01 the stiffness scales; the paper gives none for the box dimensions: 1.0.
  double scale = 1.0;
};

// The paper's scale factor of variable `which` of a section kind (see FreeVariable::scale).
double design_scale_factor(input::SectionKind kind, int which);

class DesignSpace {
 public:
  // Throws InputError if the selection does not fit the case (section::find_bad_design_variable), and
  // std::invalid_argument if `model` is not that of the case.
  DesignSpace(const input::CaseInput& c, const SectionModel& model);

  int size() const { return static_cast<int>(vars_.size()); }  // free variables
  int full_size() const { return static_cast<int>(D0_.size()); }
  const std::vector<FreeVariable>& variables() const { return vars_; }
  std::vector<std::string> names() const;
  Eigen::VectorXd lower() const;
  Eigen::VectorXd upper() const;
  Eigen::VectorXd scale() const;
  const Eigen::VectorXd& x0() const { return x0_; }  // free entries of the initial design
  const Eigen::VectorXd& D0() const { return D0_; }  // the full initial design

  // D for free values x: the initial design with the free entries replaced (no clipping to bounds).
  Eigen::VectorXd full_design(const Eigen::VectorXd& x) const;
  // The free entries of a full design D (the inverse of full_design on its image).
  Eigen::VectorXd free_values(const Eigen::VectorXd& D) const;
  // dF/dx from dF/dD: the free entries of the gradient.
  Eigen::VectorXd free_gradient(const Eigen::VectorXd& dF_dD) const;
  // dD/dx, full_size() × size(), a 0/1 matrix with one 1 per column.
  Eigen::MatrixXd jacobian() const;

 private:
  void check_size(const Eigen::VectorXd& v, Eigen::Index expected, const char* what) const;
  std::vector<FreeVariable> vars_;
  Eigen::VectorXd x0_, D0_;
};

}  // namespace rotoropt::section
