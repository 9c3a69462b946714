#include "rotoropt/sensitivity/residual_sensitivity.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <optional>
#include <stdexcept>

#include "rotoropt/core/jet.hpp"
#include "rotoropt/sensitivity/model_adjoint.hpp"
#include "rotoropt/sensitivity/tension.hpp"

namespace rotoropt::sensitivity {

namespace {

using response::kSdv;
using response::kSdw;
using response::kSlots;
using response::kSphi;
using response::kSu;
using response::kSv;
using response::kSw;

// Local inputs of one Gauss point: field values (10), rates (6), accelerations (6), u_f and its two
// rates (3) as in modal_residual.cpp, then the section properties (10) and the tension T(x) (1).
constexpr int kLocal = 25;
constexpr int kSec = section::SectionProperties<double>::size;
constexpr int kTension = kLocal + kSec;
constexpr int kIn = kTension + 1;
using JetT = Jet<kIn>;
constexpr std::array<int, 6> kRateSlot = {kSu, kSv, kSdv, kSw, kSdw, kSphi};
constexpr int kOut = kSlots + 1 + 6;  // g (10), axial load (1), root loads (6)

void check_design_size(const section::SectionModel& sections, const Eigen::VectorXd& design) {
  const int expected = section::kDesignPerElement * sections.elements;
  if (design.size() != expected)
    throw std::invalid_argument(
        fmt::format("residual sensitivity: design has {} entries, expected {}", design.size(), expected));
}

// The section loads at one point as a Jet seeded with the local inputs of residual_sensitivity: the
// field values, rates and accelerations (0-21), u_f and its rates (22-24), the section properties
// (kLocal…) and the tension (kTension); any further directions (the controls) are seeded by `ctl`.
template <class J>
response::LocalOutput<J> seeded_section_loads(
    const response::BladeModel& model, const response::SectionPoint& pt,
    const Eigen::Matrix<double, kSlots, 1>& sv, const Eigen::Matrix<double, kSlots, 1>& sd,
    const Eigen::Matrix<double, kSlots, 1>& sdd, const Eigen::VectorXd& p, const Eigen::VectorXd& pd,
    const Eigen::VectorXd& Gp, const Eigen::VectorXd& Gpd, const Eigen::VectorXd& Gpdd, double tension,
    const response::Controls<J>& ctl, double psi) {
  response::LocalState<J> st;
  for (int k = 0; k < kSlots; ++k) st.s[k] = J(sv[k], k);
  J* rates[6] = {&st.u_t, &st.v_t, &st.dv_t, &st.w_t, &st.dw_t, &st.phi_t};
  J* accs[6] = {&st.u_tt, &st.v_tt, &st.dv_tt, &st.w_tt, &st.dw_tt, &st.phi_tt};
  for (int k = 0; k < 6; ++k) {
    *rates[k] = J(sd[kRateSlot[k]], kSlots + k);
    *accs[k] = J(sdd[kRateSlot[k]], kSlots + 6 + k);
  }
  st.uf = J(-0.5 * p.dot(Gp), 22);
  st.uf_t = J(-p.dot(Gpd), 23);
  st.uf_tt = J(-(pd.dot(Gpd) + p.dot(Gpdd)), 24);
  section::SectionProperties<J> sec;
  for (int i = 0; i < kSec; ++i) sec[i] = J(model.sections[pt.element][i], kLocal + i);
  return response::section_loads_at_tension<J, J>(pt, sec, model.rotor, model.aero, st, ctl, psi,
                                                  J(tension, kTension));
}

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
                                         double psi) {
  const response::ModalBasis& b = model.basis;
  const int m = b.modes, nv = static_cast<int>(s.variables.size());
  ResidualSensitivity out;
  out.dr = Eigen::MatrixXd::Zero(m, nv);
  out.droot = Eigen::MatrixXd::Zero(6, nv);
  // Tension as in evaluate_blade: T(x) = T_outer[e] + m_e ∫_x^{x_e+1}.
  const int ne = static_cast<int>(model.sections.size());
  const std::vector<double>& xe = model.element_ends;
  const std::vector<double> T_outer = outer_tension(model);
  const response::Controls<JetT> ctl{JetT(controls[0]), JetT(controls[1]), JetT(controls[2]),
                                     JetT(controls[3]), JetT(controls[4])};
  Eigen::Matrix<double, kIn, Eigen::Dynamic> Din(kIn, nv);
  Eigen::Matrix<double, kOut, Eigen::Dynamic> Dout(kOut, nv);
  Eigen::MatrixXd extra(m, nv), states(m, 3), dBs(kSlots * nv, 3), dGs(m * nv, 2);
  Eigen::RowVectorXd gB(m * nv);
  Eigen::VectorXd Gp(m), Gpd(m), Gpdd(m);
  // Section changes by element (zero for the variables of other elements), and the tension change
  // at the points of each element that comes from the mass of elements outboard of it (Eq. for T(x)).
  std::vector<Eigen::MatrixXd> dsec_of_element(ne, Eigen::MatrixXd::Zero(kSec, nv));
  Eigen::MatrixXd dtension = Eigen::MatrixXd::Zero(ne, nv);  // outboard part; the own element's is per point
  for (int c = 0; c < nv; ++c) {
    const int e = s.element[c];
    for (int i = 0; i < kSec; ++i) dsec_of_element[e](i, c) = s.dsection[c][i];
    for (int k = 0; k < e; ++k)
      dtension(k, c) = s.dsection[c].mass * tension_per_mass(model.rotor, xe[e], xe[e + 1]);
  }
  for (std::size_t q = 0; q < b.points.size(); ++q) {
    const response::SectionPoint& pt = b.points[q];
    const int pe = pt.element;
    const auto& B = b.B[q];
    const auto& G = b.G[q];
    const double tension =
        T_outer[pe] + model.sections[pe].mass * tension_per_mass(model.rotor, pt.x, xe[pe + 1]);
    const Eigen::Matrix<double, kSlots, 1> sv = B * p, sd = B * pd, sdd = B * pdd;
    Gp.noalias() = G * p;
    Gpd.noalias() = G * pd;
    Gpdd.noalias() = G * pdd;
    // The local Jacobian on states, section and tension: one Jet pass, whatever the number of variables.
    const response::LocalOutput<JetT> o =
        seeded_section_loads<JetT>(model, pt, sv, sd, sdd, p, pd, Gp, Gpd, Gpdd, tension, ctl, psi);
    Eigen::Matrix<double, kOut, kIn> Jl;
    Eigen::Matrix<double, kSlots, 1> g;
    for (int k = 0; k < kSlots; ++k) g[k] = o.g[k].a, Jl.row(k) = o.g[k].v.transpose();
    const double Nx = o.axial_load.a;
    Jl.row(kSlots) = o.axial_load.v.transpose();
    for (int k = 0; k < 6; ++k) Jl.row(kSlots + 1 + k) = o.root[k].v.transpose();
    // Per variable, the change of the local inputs: s = B p → dB p, u_f = −½ pᵀGp → −½ pᵀdG p, ...,
    // for all variables at once: dB_j p = Σ_k p_k (column k of dB_j), from the side-by-side blocks.
    states.col(0) = p, states.col(1) = pd, states.col(2) = pdd;
    dBs.noalias() = s.dB_stack[q] * states;              // column c: [dB_1 c; …; dB_nv c]
    dGs.noalias() = s.dG_stack[q] * states.leftCols(2);  // [dG_j p], [dG_j ṗ]
    const Eigen::Map<const Eigen::MatrixXd> ds(dBs.col(0).data(), kSlots, nv),
        dsd(dBs.col(1).data(), kSlots, nv), dsdd(dBs.col(2).data(), kSlots, nv),
        dGp_all(dGs.col(0).data(), m, nv), dGpd_all(dGs.col(1).data(), m, nv);
    Din.topRows(kSlots) = ds;
    for (int k = 0; k < 6; ++k)
      Din.row(kSlots + k) = dsd.row(kRateSlot[k]), Din.row(kSlots + 6 + k) = dsdd.row(kRateSlot[k]);
    Din.row(22).noalias() = -0.5 * p.transpose() * dGp_all;
    Din.row(23).noalias() = -p.transpose() * dGpd_all;
    Din.row(24).noalias() = -(pd.transpose() * dGpd_all + pdd.transpose() * dGp_all);
    Din.middleRows(kLocal, kSec) = dsec_of_element[pe];
    Din.row(kTension) = dtension.row(pe);
    for (int c = 0; c < nv; ++c)
      if (s.element[c] == pe)
        Din(kTension, c) = s.dsection[c].mass * tension_per_mass(model.rotor, pt.x, xe[pe + 1]);
    // dBᵀ g for every variable: gᵀ [dB_1 | …] read as modes × variables.
    gB.noalias() = g.transpose() * s.dB_all[q];
    extra = Eigen::Map<const Eigen::MatrixXd>(gB.data(), m, nv);
    extra.noalias() += Nx * dGp_all;
    Dout.noalias() = Jl * Din;
    const double w = pt.weight;
    // dr += w [dBᵀ g + dG p N_x + Bᵀ dg + G p dN_x] (separate products: no temporaries).
    extra.noalias() += B.transpose() * Dout.topRows(kSlots);
    extra.noalias() += Gp * Dout.row(kSlots);
    out.dr.noalias() += w * extra;
    out.droot.noalias() += w * Dout.bottomRows(6);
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

Eigen::MatrixXd root_load_derivative(const response::BladeModel& model, const BladeModelSensitivity& s,
                                     const Eigen::VectorXd& p, const Eigen::VectorXd& pd,
                                     const Eigen::VectorXd& pdd, const Eigen::MatrixXd& dP,
                                     const Eigen::MatrixXd& dPd, const Eigen::MatrixXd& dPdd,
                                     const Eigen::Matrix<double, response::kControls, 1>& controls,
                                     const Eigen::MatrixXd& dcontrols, double psi) {
  // Jet over the local inputs of residual_sensitivity, then the five controls.
  constexpr int kCtl = kIn, kAll = kIn + response::kControls;
  using JetR = Jet<kAll>;
  const response::ModalBasis& b = model.basis;
  const int m = b.modes, nv = static_cast<int>(s.variables.size());
  if (dP.rows() != m || dP.cols() != nv || dPd.rows() != m || dPd.cols() != nv || dPdd.rows() != m ||
      dPdd.cols() != nv || dcontrols.rows() != response::kControls || dcontrols.cols() != nv)
    throw std::invalid_argument("root load derivative: state or control directions of the wrong size");
  Eigen::MatrixXd out = Eigen::MatrixXd::Zero(6, nv);
  const int ne = static_cast<int>(model.sections.size());
  const std::vector<double>& xe = model.element_ends;
  const std::vector<double> T_outer = outer_tension(model);
  const response::Controls<JetR> ctl{JetR(controls[0], kCtl + 0), JetR(controls[1], kCtl + 1),
                                     JetR(controls[2], kCtl + 2), JetR(controls[3], kCtl + 3),
                                     JetR(controls[4], kCtl + 4)};
  Eigen::Matrix<double, kAll, Eigen::Dynamic> Din(kAll, nv);
  Eigen::MatrixXd states(m, 3), dBs(kSlots * nv, 3), dGs(m * nv, 2), BdP(kSlots, nv), BdPd(kSlots, nv),
      BdPdd(kSlots, nv);
  Eigen::VectorXd Gp(m), Gpd(m), Gpdd(m);
  std::vector<Eigen::MatrixXd> dsec_of_element(ne, Eigen::MatrixXd::Zero(kSec, nv));
  Eigen::MatrixXd dtension = Eigen::MatrixXd::Zero(ne, nv);
  for (int c = 0; c < nv; ++c) {
    const int e = s.element[c];
    for (int i = 0; i < kSec; ++i) dsec_of_element[e](i, c) = s.dsection[c][i];
    for (int k = 0; k < e; ++k)
      dtension(k, c) = s.dsection[c].mass * tension_per_mass(model.rotor, xe[e], xe[e + 1]);
  }
  states.col(0) = p, states.col(1) = pd, states.col(2) = pdd;
  for (std::size_t q = 0; q < b.points.size(); ++q) {
    const response::SectionPoint& pt = b.points[q];
    const int pe = pt.element;
    const auto& B = b.B[q];
    const auto& G = b.G[q];
    const double tension =
        T_outer[pe] + model.sections[pe].mass * tension_per_mass(model.rotor, pt.x, xe[pe + 1]);
    const Eigen::Matrix<double, kSlots, 1> sv = B * p, sd = B * pd, sdd = B * pdd;
    Gp.noalias() = G * p;
    Gpd.noalias() = G * pd;
    Gpdd.noalias() = G * pdd;
    const response::LocalOutput<JetR> o =
        seeded_section_loads<JetR>(model, pt, sv, sd, sdd, p, pd, Gp, Gpd, Gpdd, tension, ctl, psi);
    Eigen::Matrix<double, 6, kAll> Jl;
    for (int k = 0; k < 6; ++k) Jl.row(k) = o.root[k].v.transpose();
    // The total change of the local inputs along each variable: the state change through B and G,
    // and the design change through dB, dG, the section and the tension (as residual_sensitivity).
    dBs.noalias() = s.dB_stack[q] * states;
    dGs.noalias() = s.dG_stack[q] * states.leftCols(2);
    BdP.noalias() = B * dP;
    BdPd.noalias() = B * dPd;
    BdPdd.noalias() = B * dPdd;
    const Eigen::Map<const Eigen::MatrixXd> ds(dBs.col(0).data(), kSlots, nv),
        dsd(dBs.col(1).data(), kSlots, nv), dsdd(dBs.col(2).data(), kSlots, nv),
        dGp_all(dGs.col(0).data(), m, nv), dGpd_all(dGs.col(1).data(), m, nv);
    Din.topRows(kSlots) = ds + BdP;
    for (int k = 0; k < 6; ++k) {
      Din.row(kSlots + k) = dsd.row(kRateSlot[k]) + BdPd.row(kRateSlot[k]);
      Din.row(kSlots + 6 + k) = dsdd.row(kRateSlot[k]) + BdPdd.row(kRateSlot[k]);
    }
    // u_f = −½ pᵀGp, u̇_f = −pᵀGṗ, ü_f = −(ṗᵀGṗ + pᵀGp̈) (G symmetric).
    Din.row(22).noalias() = -0.5 * p.transpose() * dGp_all - Gp.transpose() * dP;
    Din.row(23).noalias() = -p.transpose() * dGpd_all - Gpd.transpose() * dP - Gp.transpose() * dPd;
    Din.row(24).noalias() = -(pd.transpose() * dGpd_all + pdd.transpose() * dGp_all) -
                            2.0 * Gpd.transpose() * dPd - Gpdd.transpose() * dP - Gp.transpose() * dPdd;
    Din.middleRows(kLocal, kSec) = dsec_of_element[pe];
    Din.row(kTension) = dtension.row(pe);
    for (int c = 0; c < nv; ++c)
      if (s.element[c] == pe)
        Din(kTension, c) = s.dsection[c].mass * tension_per_mass(model.rotor, pt.x, xe[pe + 1]);
    Din.bottomRows(response::kControls) = dcontrols;
    out.noalias() += pt.weight * (Jl * Din);
  }
  return out;
}

StateAdjoint residual_adjoint(const response::BladeModel& model, const Eigen::VectorXd& p,
                              const Eigen::VectorXd& pd, const Eigen::VectorXd& pdd,
                              const Eigen::Matrix<double, response::kControls, 1>& controls, double psi,
                              const Eigen::MatrixXd& mu, const Eigen::MatrixXd& rho,
                              std::vector<BladeModelAdjoint>& adjoints) {
  constexpr int kCtl = kIn, kAll = kIn + response::kControls;
  using JetR = Jet<kAll>;
  const response::ModalBasis& b = model.basis;
  const int m = b.modes, nf = static_cast<int>(mu.cols());
  if (mu.rows() != m || rho.rows() != 6 || rho.cols() != nf || static_cast<int>(adjoints.size()) != nf ||
      p.size() != m || pd.size() != m || pdd.size() != m)
    throw std::invalid_argument("residual adjoint: weights, states or adjoints of the wrong size");
  for (BladeModelAdjoint& a : adjoints)
    if (a.B.size() != b.points.size() || a.sections.size() != model.sections.size() || a.omega.size() != m ||
        a.root_dw.size() != m)
      a = zero_model_adjoint(model);
  StateAdjoint out;
  out.p = out.pd = out.pdd = Eigen::MatrixXd::Zero(m, nf);
  out.controls = Eigen::MatrixXd::Zero(response::kControls, nf);
  const int ne = static_cast<int>(model.sections.size());
  const std::vector<double>& xe = model.element_ends;
  const std::vector<double> T_outer = outer_tension(model);
  Eigen::MatrixXd T_outer_bar = Eigen::MatrixXd::Zero(ne, nf);
  const response::Controls<JetR> ctl{JetR(controls[0], kCtl + 0), JetR(controls[1], kCtl + 1),
                                     JetR(controls[2], kCtl + 2), JetR(controls[3], kCtl + 3),
                                     JetR(controls[4], kCtl + 4)};
  Eigen::Matrix<double, kOut, Eigen::Dynamic> obar(kOut, nf);
  Eigen::Matrix<double, kAll, Eigen::Dynamic> ibar(kAll, nf);
  Eigen::Matrix<double, kOut, kAll> Jl;
  Eigen::Matrix<double, kSlots, 1> g, is, isd, isdd;
  Eigen::VectorXd Gp(m), Gpd(m), Gpdd(m), Gmu(m);
  for (std::size_t q = 0; q < b.points.size(); ++q) {
    const response::SectionPoint& pt = b.points[q];
    const int pe = pt.element;
    const auto& B = b.B[q];
    const auto& G = b.G[q];
    const double tpm_own = tension_per_mass(model.rotor, pt.x, xe[pe + 1]);
    const double tension = T_outer[pe] + model.sections[pe].mass * tpm_own;
    const Eigen::Matrix<double, kSlots, 1> sv = B * p, sd = B * pd, sdd = B * pdd;
    Gp.noalias() = G * p;
    Gpd.noalias() = G * pd;
    Gpdd.noalias() = G * pdd;
    const response::LocalOutput<JetR> o =
        seeded_section_loads<JetR>(model, pt, sv, sd, sdd, p, pd, Gp, Gpd, Gpdd, tension, ctl, psi);
    for (int k = 0; k < kSlots; ++k) g[k] = o.g[k].a, Jl.row(k) = o.g[k].v.transpose();
    const double Nx = o.axial_load.a;
    Jl.row(kSlots) = o.axial_load.v.transpose();
    for (int k = 0; k < 6; ++k) Jl.row(kSlots + 1 + k) = o.root[k].v.transpose();
    // r = Σ w [Bᵀ g + (G p) N_x]: the outputs' adjoints, then the local inputs' (one product).
    const double w = pt.weight;
    obar.topRows(kSlots).noalias() = w * B * mu;
    obar.row(kSlots).noalias() = w * Gp.transpose() * mu;
    obar.bottomRows(6) = w * rho;
    ibar.noalias() = Jl.transpose() * obar;
    for (int f = 0; f < nf; ++f) {
      BladeModelAdjoint& a = adjoints[f];
      const auto muf = mu.col(f);
      const auto in = ibar.col(f);
      // The explicit B and G of r, then the local inputs s = B p, rates, accelerations, u_f.
      is = in.head(kSlots);
      isd.setZero(), isdd.setZero();
      for (int k = 0; k < 6; ++k) isd[kRateSlot[k]] = in[kSlots + k], isdd[kRateSlot[k]] = in[kSlots + 6 + k];
      a.B[q].noalias() += (w * g) * muf.transpose();
      a.B[q].noalias() += is * p.transpose();
      a.B[q].noalias() += isd * pd.transpose();
      a.B[q].noalias() += isdd * pdd.transpose();
      const double u = in[22], ut = in[23], utt = in[24];
      a.G[q].noalias() += (w * Nx) * muf * p.transpose();
      a.G[q].noalias() -= (0.5 * u) * p * p.transpose();
      a.G[q].noalias() -= ut * p * pd.transpose();
      a.G[q].noalias() -= utt * (pd * pd.transpose() + p * pdd.transpose());
      Gmu.noalias() = G.transpose() * muf;
      out.p.col(f).noalias() += (w * Nx) * Gmu + B.transpose() * is - u * Gp - ut * Gpd - utt * Gpdd;
      out.pd.col(f).noalias() += B.transpose() * isd - ut * Gp - (2.0 * utt) * Gpd;
      out.pdd.col(f).noalias() += B.transpose() * isdd - utt * Gp;
      for (int i = 0; i < kSec; ++i) a.sections[pe][i] += in[kLocal + i];
      a.sections[pe].mass += in[kTension] * tpm_own;
      T_outer_bar(pe, f) += in[kTension];
      out.controls.col(f) += in.tail(response::kControls);
    }
  }
  // T_outer[k] = Σ_{l>k} m_l ∫ over element l: each mass carries the adjoints of the elements inboard.
  for (int f = 0; f < nf; ++f) {
    double carried = 0.0;
    for (int l = 1; l < ne; ++l) {
      carried += T_outer_bar(l - 1, f);
      adjoints[f].sections[l].mass += carried * tension_per_mass(model.rotor, xe[l], xe[l + 1]);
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
