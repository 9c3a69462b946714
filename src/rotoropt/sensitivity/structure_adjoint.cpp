#include "rotoropt/sensitivity/structure_adjoint.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>

#include "rotoropt/core/jet.hpp"
#include "rotoropt/sensitivity/element_rows.hpp"

namespace rotoropt::sensitivity {

namespace {

constexpr int kSec = section::SectionProperties<double>::size;
constexpr int kEl = structure::kElementDofs;
using Bars = Eigen::Matrix<double, kSec, Eigen::Dynamic>;  // ∂f/∂sections, one column per element

// The per-mode vectors of (A3) for one seed: X_K = sym(A Φ_Sᵀ), X_M = sym(C Φ_Sᵀ), Φ_S its modes.
struct SeedVectors {
  Eigen::MatrixXd A, C, PhiS;
};

SeedVectors seed_vectors(const structure::RotatingModes& md, const StructureAdjointSeed& seed, int n) {
  const int nm = static_cast<int>(md.omega2.size()), s = static_cast<int>(seed.modes.size());
  if ((seed.dshapes.size() > 0 && (seed.dshapes.rows() != n || seed.dshapes.cols() != s)) ||
      (seed.domega.size() > 0 && seed.domega.size() != s))
    throw std::invalid_argument("structure adjoint: seed shape or frequency bars of the wrong size");
  SeedVectors v;
  v.PhiS.resize(n, s);
  Eigen::MatrixXd alpha(nm, s), gamma(nm, s);
  const Eigen::MatrixXd coef0 = seed.dshapes.size() > 0
                                    ? Eigen::MatrixXd(md.shapes.transpose() * seed.dshapes)
                                    : Eigen::MatrixXd::Zero(nm, s);
  for (int c = 0; c < s; ++c) {
    const int i = seed.modes[c];
    if (i < 0 || i >= nm)
      throw std::invalid_argument(fmt::format("structure adjoint: mode {} out of range [0, {})", i, nm));
    const double li = md.omega2[i];
    for (int k = 0; k < nm; ++k)
      if (k != i && std::abs(li - md.omega2[k]) <= 1e-10 * std::max(1.0, std::abs(li)))
        throw std::runtime_error(
            fmt::format("structure adjoint: mode {} has a repeated frequency ({:.6g}/rev)", md.info[i].label,
                        std::sqrt(std::max(li, 0.0))));
    // (A2) in modal coordinates: a_i = Φ α_i, and C's column −λ_i a_i − ½(w_iᵀφ_i)φ_i = Φ γ_i.
    const double wphi = coef0(i, c);
    for (int k = 0; k < nm; ++k) alpha(k, c) = k == i ? 0.0 : coef0(k, c) / (li - md.omega2[k]);
    alpha(i, c) = (seed.domega.size() > 0 ? seed.domega[c] : 0.0) / (2.0 * std::sqrt(std::max(li, 1e-300)));
    gamma.col(c) = -li * alpha.col(c);
    gamma(i, c) -= 0.5 * wphi;
    v.PhiS.col(c) = md.shapes.col(i);
  }
  v.A.noalias() = md.shapes * alpha;
  v.C.noalias() = md.shapes * gamma;
  return v;
}

}  // namespace

StructureAdjointSeed structure_seed(const structure::BladeMesh& mesh,
                                    const structure::StructureResult& structure,
                                    const response::BladeModel& model, const BladeModelAdjoint& a) {
  const int N = mesh.num_elements();
  const int points = static_cast<int>(model.basis.points.size());
  if (N == 0 || points % N != 0)
    throw std::invalid_argument("structure adjoint: basis points are not a whole number per element");
  StructureAdjointSeed s;
  s.sections = a.sections;
  s.modes = model.basis.index;
  const Eigen::MatrixXd phi = response::basis_shapes(structure.modes, model.basis);
  s.dshapes = response::modal_basis_adjoint(mesh, phi, a.B, a.G, a.root_dw, a.root_dv, a.tip_w, a.tip_v,
                                            a.tip_phi, points / N);
  s.domega = a.omega;
  return s;
}

Eigen::MatrixXd structure_adjoint_gradient(const structure::BladeMesh& mesh,
                                           const section::SectionModel& model, const Eigen::VectorXd& design,
                                           const structure::StructureResult& structure,
                                           double baseline_inertia,
                                           const std::vector<StructureAdjointSeed>& seeds,
                                           const std::vector<int>& variables) {
  const int N = mesh.num_elements(), n = mesh.free_dofs, nd = static_cast<int>(design.size());
  const int ns = static_cast<int>(seeds.size());
  if (model.elements != N || nd != section::kDesignPerElement * N)
    throw std::invalid_argument(fmt::format("structure adjoint: design has {} entries, expected {}", nd,
                                            section::kDesignPerElement * N));
  std::vector<int> vars = variables;
  if (vars.empty())
    for (int j = 0; j < nd; ++j) vars.push_back(j);
  for (int j : vars)
    if (j < 0 || j >= nd)
      throw std::invalid_argument(fmt::format("structure adjoint: variable {} out of range [0, {})", j, nd));
  std::vector<SeedVectors> sv;
  sv.reserve(ns);
  for (const auto& seed : seeds) sv.push_back(seed_vectors(structure.modes, seed, n));

  // Element pass (A3): f̄_sec[e] and the bar T̄_e of the tension element e carries.
  using J11 = Jet<kSec + 1>;
  std::vector<Bars> fbar(ns, Bars::Zero(kSec, N));
  Eigen::MatrixXd Tbar = Eigen::MatrixXd::Zero(ns, N);
  std::vector<section::SectionProperties<double>> sec(N);
  for (int e = 0; e < N; ++e) sec[e] = section::element_section<double>(model, design, e);
  double tension = 0.0;  // from the tip inward, as assemble_structure
  Eigen::Matrix<double, kEl * kEl, kSec + 1> dK, dM;
  Eigen::Matrix<double, kEl, kEl> XK, XM;
  for (int e = N - 1; e >= 0; --e) {
    const auto& g = mesh.elements[e];
    section::SectionProperties<J11> sj;
    for (int i = 0; i < kSec; ++i) sj[i] = J11(sec[e][i], i);
    const auto em = structure::beam_element_matrices<J11>(g, mesh.rotor, sj, J11(tension, kSec));
    tension += structure::element_tension_increment<double>(g, mesh.rotor, sec[e].mass);
    const auto dofs = mesh.element_free_dofs(e);
    dK.setZero(), dM.setZero();
    for (int b = 0; b < kEl; ++b)
      for (int a = 0; a < kEl; ++a)
        if (dofs[a] >= 0 && dofs[b] >= 0)
          dK.row(a + kEl * b) = em.K(a, b).v.transpose(), dM.row(a + kEl * b) = em.M(a, b).v.transpose();
    for (int t = 0; t < ns; ++t) {
      const auto P = element_rows(sv[t].PhiS, dofs);
      XK.noalias() = element_rows(sv[t].A, dofs) * P.transpose();
      XM.noalias() = element_rows(sv[t].C, dofs) * P.transpose();
      const Eigen::Matrix<double, kEl, kEl> XKs = 0.5 * (XK + XK.transpose()),
                                            XMs = 0.5 * (XM + XM.transpose());
      const Eigen::Matrix<double, kSec + 1, 1> r =
          dK.transpose() * Eigen::Map<const Eigen::Matrix<double, kEl * kEl, 1>>(XKs.data()) +
          dM.transpose() * Eigen::Map<const Eigen::Matrix<double, kEl * kEl, 1>>(XMs.data());
      fbar[t].col(e) += r.head(kSec);
      Tbar(t, e) = r[kSec];
    }
  }
  // Tension of element e = Σ_{e'>e} ΔT_{e'}: its bar reaches the masses outboard; Eq. (6); own bars.
  const double cb = std::cos(mesh.rotor.precone);
  for (int t = 0; t < ns; ++t) {
    double inboard = 0.0;  // Σ_{e<e'} T̄_e
    for (int e = 0; e < N; ++e) {
      const auto& g = mesh.elements[e];
      fbar[t](0, e) += inboard * structure::element_tension_increment<double>(g, mesh.rotor, 1.0);
      inboard += Tbar(t, e);
      const double r0 = mesh.rotor.hub_offset + g.x0 * cb, r1 = mesh.rotor.hub_offset + g.x1 * cb;
      fbar[t](0, e) +=
          seeds[t].dautorotation / baseline_inertia * ((r1 * r1 * r1 - r0 * r0 * r0) / (3.0 * cb));
      if (e < static_cast<int>(seeds[t].sections.size()))
        for (int i = 0; i < kSec; ++i) fbar[t](i, e) += seeds[t].sections[e][i];
    }
  }
  // df/dD_j = f̄_sec[e_j] · ∂sec/∂D_j (Eq. 16-21), one Jet pass per element with a wanted variable.
  using J6 = Jet<section::kDesignPerElement>;
  Eigen::MatrixXd out = Eigen::MatrixXd::Zero(ns, static_cast<int>(vars.size()));
  std::vector<Eigen::Matrix<double, kSec, section::kDesignPerElement>> dsec(N);
  std::vector<bool> done(N, false);
  for (std::size_t c = 0; c < vars.size(); ++c) {
    const int e = vars[c] / section::kDesignPerElement, k = vars[c] % section::kDesignPerElement;
    if (!done[e]) {
      Eigen::Matrix<J6, Eigen::Dynamic, 1> De = design.cast<J6>();
      for (int i = 0; i < section::kDesignPerElement; ++i)
        De[section::kDesignPerElement * e + i] = J6(design[section::kDesignPerElement * e + i], i);
      const auto s6 = section::element_section<J6>(model, De, e);
      for (int i = 0; i < kSec; ++i) dsec[e].row(i) = s6[i].v.transpose();
      done[e] = true;
    }
    for (int t = 0; t < ns; ++t) out(t, static_cast<int>(c)) = fbar[t].col(e).dot(dsec[e].col(k));
  }
  return out;
}

}  // namespace rotoropt::sensitivity
