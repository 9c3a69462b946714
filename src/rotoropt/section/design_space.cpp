#include "rotoropt/section/design_space.hpp"

#include <fmt/format.h>

#include <stdexcept>

#include "rotoropt/core/errors.hpp"
#include "rotoropt/section/section_checks.hpp"

namespace rotoropt::section {

double design_scale_factor(input::SectionKind kind, int which) {
  if (which < 0 || which >= kDesignPerElement)
    throw std::invalid_argument(fmt::format("design_scale_factor: variable {} is not in 0..5", which));
  if (which == 0) return 1.0;  // m_ns
  if (which == 1) return 0.2;  // y_ns
  if (kind == input::SectionKind::boxbeam) return 1.0;
  return which == 2 ? 0.1 : 0.01;  // y0; EIy, EIz, GJ scales
}

DesignSpace::DesignSpace(const input::CaseInput& c, const SectionModel& model) {
  if (model.kind != c.blade.section || model.elements != c.blade.elements)
    throw std::invalid_argument(
        fmt::format("DesignSpace: the section model ({} elements) is not that of the case {} ({} elements)",
                    model.elements, c.path, c.blade.elements));
  if (auto p = find_bad_design_variable(c))
    throw InputError(fmt::format("{}: {}: {}", c.path, p->key, p->problem));
  const input::DesignVariablesInput dv = input::design_variables_of(c);
  const input::DesignVariableNames& names = input::design_variable_names(model.kind);
  D0_ = initial_design(c);
  for (int e1 : dv.elements) {
    if (e1 < 1 || e1 > model.elements)
      throw std::invalid_argument(fmt::format("DesignSpace: element {} is not in 1..{}", e1, model.elements));
    for (int j : dv.variables) {
      FreeVariable v;
      v.element = e1 - 1;
      v.which = j;
      v.index = kDesignPerElement * v.element + j;
      v.name = fmt::format("{}[{}]", names[j], e1);
      v.lower = dv.lower[j];
      v.upper = dv.upper[j];
      v.scale = design_scale_factor(model.kind, j);
      vars_.push_back(std::move(v));
    }
  }
  x0_ = free_values(D0_);
}

std::vector<std::string> DesignSpace::names() const {
  std::vector<std::string> out;
  for (const auto& v : vars_) out.push_back(v.name);
  return out;
}

Eigen::VectorXd DesignSpace::lower() const {
  Eigen::VectorXd out(size());
  for (int i = 0; i < size(); ++i) out[i] = vars_[i].lower;
  return out;
}
Eigen::VectorXd DesignSpace::upper() const {
  Eigen::VectorXd out(size());
  for (int i = 0; i < size(); ++i) out[i] = vars_[i].upper;
  return out;
}
Eigen::VectorXd DesignSpace::scale() const {
  Eigen::VectorXd out(size());
  for (int i = 0; i < size(); ++i) out[i] = vars_[i].scale;
  return out;
}

void DesignSpace::check_size(const Eigen::VectorXd& v, Eigen::Index expected, const char* what) const {
  if (v.size() != expected)
    throw std::invalid_argument(
        fmt::format("DesignSpace: {} has {} entries, expected {} ({} free of {} design variables)", what,
                    v.size(), expected, size(), full_size()));
}

Eigen::VectorXd DesignSpace::full_design(const Eigen::VectorXd& x) const {
  check_size(x, size(), "the free vector x");
  Eigen::VectorXd D = D0_;
  for (int i = 0; i < size(); ++i) D[vars_[i].index] = x[i];
  return D;
}

Eigen::VectorXd DesignSpace::free_values(const Eigen::VectorXd& D) const {
  check_size(D, full_size(), "the design vector D");
  Eigen::VectorXd x(size());
  for (int i = 0; i < size(); ++i) x[i] = D[vars_[i].index];
  return x;
}

Eigen::VectorXd DesignSpace::free_gradient(const Eigen::VectorXd& dF_dD) const {
  check_size(dF_dD, full_size(), "the gradient dF/dD");
  Eigen::VectorXd g(size());
  for (int i = 0; i < size(); ++i) g[i] = dF_dD[vars_[i].index];
  return g;
}

Eigen::MatrixXd DesignSpace::jacobian() const {
  Eigen::MatrixXd P = Eigen::MatrixXd::Zero(full_size(), size());
  for (int i = 0; i < size(); ++i) P(vars_[i].index, i) = 1.0;
  return P;
}

}  // namespace rotoropt::section
