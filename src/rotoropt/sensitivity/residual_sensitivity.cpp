#include "rotoropt/sensitivity/residual_sensitivity.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <optional>
#include <stdexcept>

#include "rotoropt/core/jet.hpp"
#include "rotoropt/core/jet_tape.hpp"
#include "rotoropt/response/local_inputs.hpp"
#include "rotoropt/sensitivity/model_adjoint.hpp"

namespace rotoropt::sensitivity {

namespace {

using response::kLocal;
using response::kSlots;

// Local inputs of one Gauss point (response::LocalInputs: field values, rates, accelerations, u_f and
// its two rates), then the section properties (10) and the tension T(x) (1).
constexpr int kSec = section::SectionProperties<double>::size;
constexpr int kSecAt = kLocal;
constexpr int kTension = kSecAt + kSec;
constexpr int kIn = kTension + 1;
using JetT = Jet<kIn>;
constexpr int kOut = kSlots + 1 + 6;  // g (10), axial load (1), root loads (6)

void check_design_size(const section::SectionModel& sections, const Eigen::VectorXd& design) {
  const int expected = section::kDesignPerElement * sections.elements;
  if (design.size() != expected)
    throw std::invalid_argument(
        fmt::format("residual sensitivity: design has {} entries, expected {}", design.size(), expected));
}

// The section loads at one point as a Jet seeded with the inputs of residual_sensitivity: the local
// inputs (response::LocalInputs), the section properties (kSecAt…) and the tension (kTension); any
// further directions (the controls) are seeded by `ctl`.
template <class J>
response::LocalOutput<J> seeded_section_loads(const response::BladeModel& model,
                                              const response::PointBase& pb, const response::Controls<J>& ctl,
                                              double psi) {
  const response::LocalState<J> st = response::seeded_local_state<J>(pb.x, 0);
  section::SectionProperties<J> sec;
  for (int i = 0; i < kSec; ++i) sec[i] = J(model.sections[pb.pt.element][i], kSecAt + i);
  return response::section_loads_at_tension<J, J>(pb.pt, sec, model.rotor, model.aero, st, ctl, psi,
                                                  J(pb.pt.tension, kTension));
}

// The explicit design directions of the inputs at each point (Eq. 8, states fixed): the local inputs
// through the basis (dB p, dG p, ...), the section properties of each variable's element and the
// tension T(x) through the masses at and outboard of the point. Rows [0, kIn) of Din (kIn × nv).
class DesignDirections {
 public:
  DesignDirections(const response::BladeModel& model, const BladeModelSensitivity& s,
                   const Eigen::VectorXd& p, const Eigen::VectorXd& pd, const Eigen::VectorXd& pdd)
      : model_(model), s_(s) {
    const int ne = static_cast<int>(model.sections.size()), m = model.basis.modes;
    nv_ = static_cast<int>(s.variables.size());
    const std::vector<double>& xe = model.element_ends;
    dsec_of_element_.assign(ne, Eigen::MatrixXd::Zero(kSec, nv_));
    dtension_ = Eigen::MatrixXd::Zero(ne, nv_);  // outboard part; the own element's is per point
    for (int c = 0; c < nv_; ++c) {
      const int e = s.element[c];
      for (int i = 0; i < kSec; ++i) dsec_of_element_[e](i, c) = s.dsection[c][i];
      for (int k = 0; k < e; ++k)
        dtension_(k, c) = s.dsection[c].mass * response::tension_per_mass(model.rotor, xe[e], xe[e + 1]);
    }
    states_.resize(m, 3);
    states_.col(0) = p, states_.col(1) = pd, states_.col(2) = pdd;
    dBs_.resize(kSlots * nv_, 3), dGs_.resize(m * nv_, 2);
  }

  template <class DIN>
  void set(const response::PointBase& pb, DIN& Din) {
    const int m = model_.basis.modes, nv = nv_, pe = pb.pt.element;
    // dB_j p for all j at once: dB_j p = Σ_k p_k (column k of dB_j), from the stacked blocks.
    dBs_.noalias() = s_.dB_stack[pb.q] * states_;              // column c: [dB_1 c; …; dB_nv c]
    dGs_.noalias() = s_.dG_stack[pb.q] * states_.leftCols(2);  // [dG_j p], [dG_j ṗ]
    const Eigen::Map<const Eigen::MatrixXd> ds(dBs_.col(0).data(), kSlots, nv),
        dsd(dBs_.col(1).data(), kSlots, nv), dsdd(dBs_.col(2).data(), kSlots, nv),
        dGp(dGs_.col(0).data(), m, nv), dGpd(dGs_.col(1).data(), m, nv);
    response::set_basis_directions(pb, ds, dsd, dsdd, dGp, dGpd, Din);
    Din.middleRows(kSecAt, kSec) = dsec_of_element_[pe];
    Din.row(kTension) = dtension_.row(pe);
    for (int c = 0; c < nv; ++c)
      if (s_.element[c] == pe) Din(kTension, c) = s_.dsection[c].mass * pb.own_tension;
  }
  // dG_j p of the last `set`, modes × variables.
  Eigen::Map<const Eigen::MatrixXd> dGp() const { return {dGs_.col(0).data(), model_.basis.modes, nv_}; }

 private:
  const response::BladeModel& model_;
  const BladeModelSensitivity& s_;
  int nv_ = 0;
  std::vector<Eigen::MatrixXd> dsec_of_element_;
  Eigen::MatrixXd dtension_, states_, dBs_, dGs_;
};

}  // namespace

BladeModelSensitivity blade_model_sensitivity(const structure::BladeMesh& mesh,
                                              const section::SectionModel& sections,
                                              const Eigen::VectorXd& design,
                                              const structure::StructureResult& structure,
                                              const response::BladeModel& model, std::vector<int> variables) {
  check_design_size(sections, design);  // before the structure sensitivities index into it
  const StructureSensitivity ss =
      structure_sensitivity(mesh, sections, design, structure, 1.0, model.basis.index);
  return blade_model_sensitivity(mesh, sections, design, structure, ss, model, std::move(variables));
}

BladeModelSensitivity blade_model_sensitivity(const structure::BladeMesh& mesh,
                                              const section::SectionModel& sections,
                                              const Eigen::VectorXd& design,
                                              const structure::StructureResult& structure,
                                              const StructureSensitivity& ss,
                                              const response::BladeModel& model, std::vector<int> variables) {
  check_design_size(sections, design);
  const int nd = static_cast<int>(design.size());
  // The basis modes' columns among the structure sensitivities' shape modes.
  std::vector<int> column;
  for (int k : model.basis.index) {
    const auto it = std::find(ss.shape_modes.begin(), ss.shape_modes.end(), k);
    if (it == ss.shape_modes.end()) break;
    column.push_back(static_cast<int>(it - ss.shape_modes.begin()));
  }
  if (column.size() != model.basis.index.size() || static_cast<int>(ss.dshapes.size()) != nd)
    throw std::invalid_argument(
        "residual sensitivity: the structure sensitivities must give the basis mode shapes for every "
        "variable");
  const int N = mesh.num_elements();
  const int gp = static_cast<int>(model.basis.points.size()) / N;
  if (gp * N != static_cast<int>(model.basis.points.size()))
    throw std::invalid_argument("residual sensitivity: basis points are not a whole number per element");
  if (variables.empty())
    for (int j = 0; j < nd; ++j) variables.push_back(j);
  for (int j : variables)
    if (j < 0 || j >= nd)
      throw std::invalid_argument(
          fmt::format("residual sensitivity: design variable {} out of range [0, {})", j, nd));

  BladeModelSensitivity s;
  s.variables = variables;
  const Eigen::MatrixXd phi = response::basis_shapes(structure.modes, model.basis);
  // Section derivatives: the six variables of an element act on its own section only (design.hpp).
  using J6 = Jet<section::kDesignPerElement>;
  std::vector<std::optional<section::SectionProperties<J6>>> by_element(N);
  for (int j : variables) {
    const int e = j / section::kDesignPerElement, k = j % section::kDesignPerElement;
    if (!by_element[e]) {
      Eigen::Matrix<J6, Eigen::Dynamic, 1> D = design.cast<J6>();
      for (int i = 0; i < section::kDesignPerElement; ++i)
        D[section::kDesignPerElement * e + i] = J6(design[section::kDesignPerElement * e + i], i);
      by_element[e] = section::element_section<J6>(sections, D, e);
    }
    section::SectionProperties<double> d;
    for (int i = 0; i < kSec; ++i) d[i] = (*by_element[e])[i].v[k];
    s.element.push_back(e);
    s.dsection.push_back(d);
    // The basis moves with the mode shapes (exact modal expansion) and the frequencies (Eq. 7).
    Eigen::VectorXd domega(model.basis.modes);
    for (int c = 0; c < model.basis.modes; ++c) domega[c] = ss.dfrequency(model.basis.index[c], j);
    if (ss.dshapes[j].cols() == 0)
      throw std::invalid_argument(fmt::format(
          "residual sensitivity: the structure sensitivities were computed without variable {}", j));
    Eigen::MatrixXd dphi(phi.rows(), model.basis.modes);
    for (int c = 0; c < model.basis.modes; ++c) dphi.col(c) = ss.dshapes[j].col(column[c]);
    s.basis.push_back(response::modal_basis_derivative(mesh, phi, dphi, domega, gp));
  }
  const int m = model.basis.modes, nv = static_cast<int>(variables.size());
  const std::size_t points = model.basis.points.size();
  s.dB_all.assign(points, Eigen::MatrixXd(kSlots, m * nv));
  s.dB_stack.assign(points, Eigen::MatrixXd(kSlots * nv, m));
  s.dG_stack.assign(points, Eigen::MatrixXd(m * nv, m));
  for (std::size_t q = 0; q < points; ++q)
    for (int c = 0; c < nv; ++c) {
      s.dB_all[q].middleCols(m * c, m) = s.basis[c].dB[q];
      s.dB_stack[q].middleRows(kSlots * c, kSlots) = s.basis[c].dB[q];
      s.dG_stack[q].middleRows(m * c, m) = s.basis[c].dG[q];
    }
  return s;
}

ResidualSensitivity residual_sensitivity(const response::BladeModel& model, const BladeModelSensitivity& s,
                                         const Eigen::VectorXd& p, const Eigen::VectorXd& pd,
                                         const Eigen::VectorXd& pdd,
                                         const Eigen::Matrix<double, response::kControls, 1>& controls,
                                         double psi, const Eigen::Vector2d& inflow_1) {
  const response::ModalBasis& b = model.basis;
  const int m = b.modes, nv = static_cast<int>(s.variables.size());
  const bool dynamic = model.aero.inflow == input::InflowModel::pitt_peters;
  ResidualSensitivity out;
  out.dr = Eigen::MatrixXd::Zero(m, nv);
  out.droot = Eigen::MatrixXd::Zero(6, nv);
  if (dynamic) out.ddisk = Eigen::MatrixXd::Zero(2, nv);
  const std::vector<double> T_outer = response::outer_tension(model);
  response::Controls<JetT> ctl{JetT(controls[0]), JetT(controls[1]), JetT(controls[2]), JetT(controls[3]),
                               JetT(controls[4])};
  if (dynamic) ctl.lambda_1s = JetT(inflow_1[0]), ctl.lambda_1c = JetT(inflow_1[1]);
  Eigen::Matrix<double, 2, kIn> Jdisk;
  Eigen::Matrix<double, kIn, Eigen::Dynamic> Din(kIn, nv);
  Eigen::Matrix<double, kOut, Eigen::Dynamic> Dout(kOut, nv);
  Eigen::MatrixXd extra(m, nv);
  Eigen::RowVectorXd gB(m * nv);
  DesignDirections dirs(model, s, p, pd, pdd);
  response::PointBase pb;
  for (std::size_t q = 0; q < b.points.size(); ++q) {
    response::make_point_base(model, T_outer, q, p, pd, pdd, pb);
    const auto& B = b.B[q];
    // The local Jacobian on states, section and tension: one Jet pass, whatever the number of variables.
    const response::LocalOutput<JetT> o = seeded_section_loads<JetT>(model, pb, ctl, psi);
    Eigen::Matrix<double, kOut, kIn> Jl;
    Eigen::Matrix<double, kSlots, 1> g;
    for (int k = 0; k < kSlots; ++k) g[k] = o.g[k].a, Jl.row(k) = o.g[k].v.transpose();
    const double Nx = o.axial_load.a;
    Jl.row(kSlots) = o.axial_load.v.transpose();
    for (int k = 0; k < 6; ++k) Jl.row(kSlots + 1 + k) = o.root[k].v.transpose();
    // Per variable, the change of the inputs: s = B p → dB p, u_f = −½ pᵀGp → −½ pᵀdG p, ...
    dirs.set(pb, Din);
    // dBᵀ g for every variable: gᵀ [dB_1 | …] read as modes × variables.
    gB.noalias() = g.transpose() * s.dB_all[q];
    extra = Eigen::Map<const Eigen::MatrixXd>(gB.data(), m, nv);
    extra.noalias() += Nx * dirs.dGp();
    Dout.noalias() = Jl * Din;
    const double w = pb.pt.weight;
    // dr += w [dBᵀ g + dG p N_x + Bᵀ dg + G p dN_x] (separate products: no temporaries).
    extra.noalias() += B.transpose() * Dout.topRows(kSlots);
    extra.noalias() += pb.Gp * Dout.row(kSlots);
    out.dr.noalias() += w * extra;
    out.droot.noalias() += w * Dout.bottomRows(6);
    if (dynamic) {  // D = (∫f_z, ∫R_x f_z): the inflow equations' forcing (DI-1)
      Jdisk.row(0) = o.disk_load.v.transpose();
      Jdisk.row(1) = (o.disk_arm * o.disk_load).v.transpose();
      out.ddisk.noalias() += w * (Jdisk * Din);
    }
  }
  // Root springs and lag damper (articulated) through the root rows, and 2 ζ dω ṗ.
  for (int c = 0; c < nv; ++c) {
    const auto& d = s.basis[c];
    if (model.articulated)
      out.dr.col(c) +=
          model.flap_spring *
              (d.droot_dw.transpose() * b.root_dw.dot(p) + b.root_dw.transpose() * d.droot_dw.dot(p)) +
          model.lag_spring *
              (d.droot_dv.transpose() * b.root_dv.dot(p) + b.root_dv.transpose() * d.droot_dv.dot(p)) +
          model.lag_damper *
              (d.droot_dv.transpose() * b.root_dv.dot(pd) + b.root_dv.transpose() * d.droot_dv.dot(pd));
    if (model.structural_damping > 0.0)
      out.dr.col(c) += (2.0 * model.structural_damping) * d.domega.cwiseProduct(pd);
  }
  return out;
}

namespace {

// root_load_derivative's pass: a Jet over the local inputs of residual_sensitivity, the five controls
// and (X = 2, dynamic inflow) λₛ, λ_c.
template <int X>
Eigen::MatrixXd root_load_pass(const response::BladeModel& model, const BladeModelSensitivity& s,
                               const Eigen::VectorXd& p, const Eigen::VectorXd& pd,
                               const Eigen::VectorXd& pdd, const Eigen::MatrixXd& dP,
                               const Eigen::MatrixXd& dPd, const Eigen::MatrixXd& dPdd,
                               const Eigen::Matrix<double, response::kControls, 1>& controls,
                               const Eigen::MatrixXd& dcontrols, double psi, const Eigen::Vector2d& inflow_1,
                               const Eigen::MatrixXd& dinflow_1) {
  constexpr int kCtl = kIn, kAll = kIn + response::kControls + X;
  using JetR = Jet<kAll>;
  const response::ModalBasis& b = model.basis;
  const int m = b.modes, nv = static_cast<int>(s.variables.size());
  if (dP.rows() != m || dP.cols() != nv || dPd.rows() != m || dPd.cols() != nv || dPdd.rows() != m ||
      dPdd.cols() != nv || dcontrols.rows() != response::kControls || dcontrols.cols() != nv)
    throw std::invalid_argument("root load derivative: state or control directions of the wrong size");
  Eigen::MatrixXd out = Eigen::MatrixXd::Zero(6, nv);
  const std::vector<double> T_outer = response::outer_tension(model);
  response::Controls<JetR> ctl{JetR(controls[0], kCtl + 0), JetR(controls[1], kCtl + 1),
                               JetR(controls[2], kCtl + 2), JetR(controls[3], kCtl + 3),
                               JetR(controls[4], kCtl + 4)};
  if constexpr (X == 2) {
    constexpr int kNu = kCtl + response::kControls;
    ctl.lambda_1s = JetR(inflow_1[0], kNu), ctl.lambda_1c = JetR(inflow_1[1], kNu + 1);
  } else {
    (void)inflow_1, (void)dinflow_1;
  }
  Eigen::Matrix<double, kAll, Eigen::Dynamic> Din(kAll, nv);
  DesignDirections dirs(model, s, p, pd, pdd);
  response::PointBase pb;
  for (std::size_t q = 0; q < b.points.size(); ++q) {
    response::make_point_base(model, T_outer, q, p, pd, pdd, pb);
    const response::LocalOutput<JetR> o = seeded_section_loads<JetR>(model, pb, ctl, psi);
    Eigen::Matrix<double, 6, kAll> Jl;
    for (int k = 0; k < 6; ++k) Jl.row(k) = o.root[k].v.transpose();
    // The total change of the inputs along each variable: the design change through dB, dG, the
    // section and the tension (as residual_sensitivity), and the state change through B and G.
    dirs.set(pb, Din);
    response::add_state_directions(pb, b.B[q], dP, dPd, dPdd, Din);
    Din.middleRows(kCtl, response::kControls) = dcontrols;
    if constexpr (X == 2) Din.bottomRows(2) = dinflow_1;
    out.noalias() += pb.pt.weight * (Jl * Din);
  }
  return out;
}

}  // namespace

Eigen::MatrixXd root_load_derivative(const response::BladeModel& model, const BladeModelSensitivity& s,
                                     const Eigen::VectorXd& p, const Eigen::VectorXd& pd,
                                     const Eigen::VectorXd& pdd, const Eigen::MatrixXd& dP,
                                     const Eigen::MatrixXd& dPd, const Eigen::MatrixXd& dPdd,
                                     const Eigen::Matrix<double, response::kControls, 1>& controls,
                                     const Eigen::MatrixXd& dcontrols, double psi,
                                     const Eigen::Vector2d& inflow_1, const Eigen::MatrixXd& dinflow_1) {
  const int nv = static_cast<int>(s.variables.size());
  if (dinflow_1.size() > 0 && (dinflow_1.rows() != 2 || dinflow_1.cols() != nv))
    throw std::invalid_argument("root load derivative: inflow directions of the wrong size");
  if (model.aero.inflow == input::InflowModel::pitt_peters)
    return root_load_pass<2>(
        model, s, p, pd, pdd, dP, dPd, dPdd, controls, dcontrols, psi, inflow_1,
        dinflow_1.size() > 0 ? dinflow_1 : Eigen::MatrixXd(Eigen::MatrixXd::Zero(2, nv)));
  return root_load_pass<0>(model, s, p, pd, pdd, dP, dPd, dPdd, controls, dcontrols, psi, inflow_1,
                           dinflow_1);
}

StateAdjoint residual_adjoint(const response::BladeModel& model, const Eigen::VectorXd& p,
                              const Eigen::VectorXd& pd, const Eigen::VectorXd& pdd,
                              const Eigen::Matrix<double, response::kControls, 1>& controls, double psi,
                              const Eigen::MatrixXd& mu, const Eigen::MatrixXd& rho,
                              std::vector<BladeModelAdjoint>& adjoints, const Eigen::Vector2d& inflow_1,
                              const Eigen::MatrixXd& disk) {
  constexpr int kCtl = kIn;
  using TR = TapedJet<0>;  // reverse mode over the values: one sweep for all nf weight sets
  thread_local JetTape<0> tape;
  const JetTape<0>::Scope scope(tape);
  const response::ModalBasis& b = model.basis;
  const int m = b.modes, nf = static_cast<int>(mu.cols());
  if (mu.rows() != m || rho.rows() != 6 || rho.cols() != nf || static_cast<int>(adjoints.size()) != nf ||
      p.size() != m || pd.size() != m || pdd.size() != m)
    throw std::invalid_argument("residual adjoint: weights, states or adjoints of the wrong size");
  const bool dynamic = model.aero.inflow == input::InflowModel::pitt_peters;
  if (disk.size() > 0 && (!dynamic || disk.rows() != 2 || disk.cols() != nf))
    throw std::invalid_argument(
        "residual adjoint: disk-load weights of the wrong size or without dynamic inflow");
  constexpr int kNu = kIn + response::kControls;  // λₛ, λ_c: tape nodes after the controls
  for (BladeModelAdjoint& a : adjoints)
    if (a.B.size() != b.points.size() || a.sections.size() != model.sections.size() || a.omega.size() != m ||
        a.root_dw.size() != m)
      a = zero_model_adjoint(model);
  StateAdjoint out;
  out.p = out.pd = out.pdd = Eigen::MatrixXd::Zero(m, nf);
  out.controls = Eigen::MatrixXd::Zero(response::kControls, nf);
  out.inflow_1 = Eigen::MatrixXd::Zero(2, nf);
  const int ne = static_cast<int>(model.sections.size());
  const std::vector<double>& xe = model.element_ends;
  const std::vector<double> T_outer = response::outer_tension(model);
  Eigen::MatrixXd T_outer_bar = Eigen::MatrixXd::Zero(ne, nf);
  Eigen::Matrix<double, kOut, Eigen::Dynamic> obar(kOut, nf);
  Eigen::Matrix<double, kIn + response::kControls, Eigen::Dynamic> ibar(kIn + response::kControls, nf);
  Eigen::Matrix<double, kSlots, 1> g;
  Eigen::VectorXd Gmu(m);
  response::PointBase pb;
  for (std::size_t q = 0; q < b.points.size(); ++q) {
    response::make_point_base(model, T_outer, q, p, pd, pdd, pb);
    const int pe = pb.pt.element;
    const auto& B = b.B[q];
    const auto& G = b.G[q];
    // The inputs as tape nodes 0 … kIn + 4 in the order of the layout (local inputs, sections, tension,
    // controls), then the section loads recorded.
    tape.clear();
    response::LocalState<TR> st;
    const std::array<TR*, kLocal> e = response::local_entries(st);
    for (int i = 0; i < kLocal; ++i) *e[i] = TR::input(Jet<0>(pb.x[i]));
    section::SectionProperties<TR> sec;
    for (int i = 0; i < kSec; ++i) sec[i] = TR::input(Jet<0>(model.sections[pe][i]));
    const TR tension = TR::input(Jet<0>(pb.pt.tension));
    const TR c0 = TR::input(Jet<0>(controls[0])), c1 = TR::input(Jet<0>(controls[1])),
             c2 = TR::input(Jet<0>(controls[2])), c3 = TR::input(Jet<0>(controls[3])),
             c4 = TR::input(Jet<0>(controls[4]));
    response::Controls<TR> ctl{c0, c1, c2, c3, c4};
    if (dynamic)
      ctl.lambda_1s = TR::input(Jet<0>(inflow_1[0])), ctl.lambda_1c = TR::input(Jet<0>(inflow_1[1]));
    const response::LocalOutput<TR> o = response::section_loads_at_tension<TR, TR>(
        pb.pt, sec, model.rotor, model.aero, st, ctl, psi, tension);
    for (int k = 0; k < kSlots; ++k) g[k] = o.g[k].x.a;
    const double Nx = o.axial_load.x.a;
    const TR moment = disk.size() > 0 ? TR(o.disk_arm * o.disk_load) : TR();  // D = (∫f_z, ∫R_x f_z)
    // r = Σ w [Bᵀ g + (G p) N_x]: the outputs' adjoints, then the inputs' (one sweep, kCtl = kIn).
    const double w = pb.pt.weight;
    obar.topRows(kSlots).noalias() = w * B * mu;
    obar.row(kSlots).noalias() = w * pb.Gp.transpose() * mu;
    obar.bottomRows(6) = w * rho;
    tape.reset_adjoints(nf);
    const TR* outs[kOut] = {&o.g[0],    &o.g[1],    &o.g[2],    &o.g[3],    &o.g[4],       &o.g[5],
                            &o.g[6],    &o.g[7],    &o.g[8],    &o.g[9],    &o.axial_load, &o.root[0],
                            &o.root[1], &o.root[2], &o.root[3], &o.root[4], &o.root[5]};
    for (int k = 0; k < kOut; ++k)
      if (outs[k]->id >= 0)
        for (int f = 0; f < nf; ++f) tape.value_adjoint(outs[k]->id, f) += obar(k, f);
    if (disk.size() > 0) {
      for (int f = 0; f < nf; ++f) {
        if (o.disk_load.id >= 0) tape.value_adjoint(o.disk_load.id, f) += w * disk(0, f);
        if (moment.id >= 0) tape.value_adjoint(moment.id, f) += w * disk(1, f);
      }
    }
    tape.sweep();
    for (int i = 0; i < kCtl + response::kControls; ++i)
      for (int f = 0; f < nf; ++f) ibar(i, f) = tape.value_adjoint(i, f);
    if (dynamic)
      for (int f = 0; f < nf; ++f)
        out.inflow_1(0, f) += tape.value_adjoint(kNu, f),
            out.inflow_1(1, f) += tape.value_adjoint(kNu + 1, f);
    for (int f = 0; f < nf; ++f) {
      BladeModelAdjoint& a = adjoints[f];
      const auto muf = mu.col(f);
      const auto in = ibar.col(f);
      // The explicit B and G of r, then the local inputs (s = B p, ..., u_f) onto B, G and the states.
      a.B[q].noalias() += (w * g) * muf.transpose();
      a.G[q].noalias() += (w * Nx) * muf * p.transpose();
      Gmu.noalias() = G.transpose() * muf;
      out.p.col(f).noalias() += (w * Nx) * Gmu;
      response::add_local_input_adjoint(pb, B, in, a.B[q], a.G[q], out.p.col(f), out.pd.col(f),
                                        out.pdd.col(f));
      for (int i = 0; i < kSec; ++i) a.sections[pe][i] += in[kSecAt + i];
      a.sections[pe].mass += in[kTension] * pb.own_tension;
      T_outer_bar(pe, f) += in[kTension];
      out.controls.col(f) += in.tail(response::kControls);
    }
  }
  // T_outer[k] = Σ_{l>k} m_l ∫ over element l: each mass carries the adjoints of the elements inboard.
  for (int f = 0; f < nf; ++f) {
    double carried = 0.0;
    for (int l = 1; l < ne; ++l) {
      carried += T_outer_bar(l - 1, f);
      adjoints[f].sections[l].mass += carried * response::tension_per_mass(model.rotor, xe[l], xe[l + 1]);
    }
  }
  // Root springs and lag damper (articulated) through the root rows, and 2 ζ ω ṗ.
  for (int f = 0; f < nf; ++f) {
    BladeModelAdjoint& a = adjoints[f];
    const Eigen::VectorXd muf = mu.col(f);
    if (model.articulated) {
      const double wp = b.root_dw.dot(p), wm = b.root_dw.dot(muf);
      const double vp = b.root_dv.dot(p), vd = b.root_dv.dot(pd), vm = b.root_dv.dot(muf);
      a.root_dw += model.flap_spring * (wp * muf.transpose() + wm * p.transpose());
      a.root_dv += model.lag_spring * (vp * muf.transpose() + vm * p.transpose()) +
                   model.lag_damper * (vd * muf.transpose() + vm * pd.transpose());
      out.p.col(f) +=
          (model.flap_spring * wm) * b.root_dw.transpose() + (model.lag_spring * vm) * b.root_dv.transpose();
      out.pd.col(f) += (model.lag_damper * vm) * b.root_dv.transpose();
    }
    if (model.structural_damping > 0.0) {
      a.omega += (2.0 * model.structural_damping) * muf.cwiseProduct(pd);
      out.pd.col(f) += (2.0 * model.structural_damping) * b.omega.cwiseProduct(muf);
    }
  }
  return out;
}

Eigen::MatrixXd tip_w_sensitivity(const BladeModelSensitivity& s) {
  const int nv = static_cast<int>(s.variables.size());
  Eigen::MatrixXd out(nv > 0 ? s.basis[0].dtip_w.size() : 0, nv);
  for (int c = 0; c < nv; ++c) out.col(c) = s.basis[c].dtip_w.transpose();
  return out;
}

}  // namespace rotoropt::sensitivity
