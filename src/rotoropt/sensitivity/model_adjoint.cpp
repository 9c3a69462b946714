#include "rotoropt/sensitivity/model_adjoint.hpp"

namespace rotoropt::sensitivity {

namespace {

constexpr int kSec = section::SectionProperties<double>::size;

double dot(const Eigen::RowVectorXd& a, const Eigen::RowVectorXd& b) {
  return a.size() == 0 || b.size() == 0 ? 0.0 : a.dot(b);
}

void add(Eigen::RowVectorXd& a, const Eigen::RowVectorXd& b, double scale) {
  if (b.size() == 0) return;
  if (a.size() == 0) a = Eigen::RowVectorXd::Zero(b.size());
  a += scale * b;
}

}  // namespace

BladeModelAdjoint zero_model_adjoint(const response::BladeModel& model) {
  const response::ModalBasis& b = model.basis;
  const int m = b.modes;
  BladeModelAdjoint a;
  section::SectionProperties<double> zero;
  for (int i = 0; i < kSec; ++i) zero[i] = 0.0;
  a.sections.assign(model.sections.size(), zero);
  a.B.assign(b.points.size(),
             Eigen::Matrix<double, response::kSlots, Eigen::Dynamic>::Zero(response::kSlots, m));
  a.G.assign(b.points.size(), Eigen::MatrixXd::Zero(m, m));
  a.root_dw = a.root_dv = a.tip_w = a.tip_v = a.tip_phi = Eigen::RowVectorXd::Zero(m);
  a.omega = Eigen::VectorXd::Zero(m);
  return a;
}

void accumulate(BladeModelAdjoint& a, const BladeModelAdjoint& b, double scale) {
  if (a.sections.size() < b.sections.size()) {
    section::SectionProperties<double> zero;
    for (int i = 0; i < kSec; ++i) zero[i] = 0.0;
    a.sections.resize(b.sections.size(), zero);
  }
  for (std::size_t e = 0; e < b.sections.size(); ++e)
    for (int i = 0; i < kSec; ++i) a.sections[e][i] += scale * b.sections[e][i];
  if (a.B.size() < b.B.size()) a.B.resize(b.B.size());
  for (std::size_t q = 0; q < b.B.size(); ++q) {
    if (b.B[q].size() == 0) continue;
    if (a.B[q].size() == 0) a.B[q].setZero(response::kSlots, b.B[q].cols());
    a.B[q] += scale * b.B[q];
  }
  if (a.G.size() < b.G.size()) a.G.resize(b.G.size());
  for (std::size_t q = 0; q < b.G.size(); ++q) {
    if (b.G[q].size() == 0) continue;
    if (a.G[q].size() == 0) a.G[q].setZero(b.G[q].rows(), b.G[q].cols());
    a.G[q] += scale * b.G[q];
  }
  add(a.root_dw, b.root_dw, scale);
  add(a.root_dv, b.root_dv, scale);
  add(a.tip_w, b.tip_w, scale);
  add(a.tip_v, b.tip_v, scale);
  add(a.tip_phi, b.tip_phi, scale);
  if (b.omega.size() > 0) {
    if (a.omega.size() == 0) a.omega = Eigen::VectorXd::Zero(b.omega.size());
    a.omega += scale * b.omega;
  }
}

double contract(const BladeModelAdjoint& a, const BladeModelSensitivity& s, int c) {
  const response::ModalBasisDerivative& d = s.basis[c];
  double sum = 0.0;
  // Sections: the variable's own element; the tension's dependence is folded into the masses.
  const int e = s.element[c];
  if (e < static_cast<int>(a.sections.size()))
    for (int i = 0; i < kSec; ++i) sum += a.sections[e][i] * s.dsection[c][i];
  for (std::size_t q = 0; q < a.B.size() && q < d.dB.size(); ++q)
    if (a.B[q].size() > 0) sum += a.B[q].cwiseProduct(d.dB[q]).sum();
  for (std::size_t q = 0; q < a.G.size() && q < d.dG.size(); ++q)
    if (a.G[q].size() > 0) sum += a.G[q].cwiseProduct(d.dG[q]).sum();
  sum += dot(a.root_dw, d.droot_dw) + dot(a.root_dv, d.droot_dv) + dot(a.tip_w, d.dtip_w) +
         dot(a.tip_v, d.dtip_v) + dot(a.tip_phi, d.dtip_phi);
  if (a.omega.size() > 0 && d.domega.size() > 0) sum += a.omega.dot(d.domega);
  return sum;
}

}  // namespace rotoropt::sensitivity
