#include "rotoropt/sensitivity/structure_sensitivity.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>

#include "rotoropt/core/jet.hpp"
#include "rotoropt/sensitivity/element_rows.hpp"

namespace rotoropt::sensitivity {

namespace {

constexpr int kEl = structure::kElementDofs;
constexpr int kDir = section::kDesignPerElement + 1;  // the element's six variables, then its tension
using Block = Eigen::Matrix<double, kEl, kEl>;

// Projections of one element matrix derivative dX (symmetric part): Φᵀ dX Φ_S and diag(Φᵀ dX Φ), from
// the element's rows of Φ (Pe) and of Φ_S (PeS) only.
struct Projection {
  Eigen::MatrixXd S;  // modes × shape modes
  Eigen::VectorXd d;  // modes
};

Projection project(const Block& dX, const Eigen::Matrix<double, kEl, Eigen::Dynamic>& Pe,
                   const Eigen::Matrix<double, kEl, Eigen::Dynamic>& PeS) {
  const Block sym = 0.5 * (dX + dX.transpose());
  Projection p;
  p.S.noalias() = Pe.transpose() * (sym * PeS);
  p.d = (Pe.cwiseProduct(sym * Pe)).colwise().sum().transpose();
  return p;
}

}  // namespace

StructureSensitivity structure_sensitivity(const structure::BladeMesh& mesh,
                                           const section::SectionModel& model, const Eigen::VectorXd& design,
                                           const structure::StructureResult& structure,
                                           double baseline_inertia, const std::vector<int>& shape_modes,
                                           const std::vector<int>& variables) {
  const int nd = static_cast<int>(design.size()), n = mesh.free_dofs;
  const structure::RotatingModes& md = structure.modes;
  const Eigen::MatrixXd& Phi = md.shapes;
  const int nm = static_cast<int>(md.omega2.size()), ns = static_cast<int>(shape_modes.size());
  StructureSensitivity s;
  s.domega2 = Eigen::MatrixXd::Zero(nm, nd);
  s.dfrequency = Eigen::MatrixXd::Zero(nm, nd);
  s.dautorotation_ratio = Eigen::RowVectorXd::Zero(nd);
  std::vector<bool> wanted(nd, variables.empty());
  for (int j : variables) {
    if (j < 0 || j >= nd)
      throw std::invalid_argument(
          fmt::format("structure sensitivity: variable {} out of range [0, {})", j, nd));
    wanted[j] = true;
  }
  s.shape_modes = shape_modes;
  for (int i : shape_modes)
    for (int k = 0; k < nm; ++k)
      if (k != i && std::abs(md.omega2[i] - md.omega2[k]) <= 1e-10 * std::max(1.0, std::abs(md.omega2[i])))
        throw std::runtime_error(
            fmt::format("mode shape sensitivity: mode {} has a repeated frequency ({:.6g}/rev)",
                        md.info[i].label, std::sqrt(std::max(md.omega2[i], 0.0))));
  const int N = std::min(mesh.num_elements(), nd / section::kDesignPerElement);
  Eigen::MatrixXd PhiS(n, ns);
  for (int c = 0; c < ns; ++c) PhiS.col(c) = Phi.col(shape_modes[c]);
  // The tension each element carries (assemble_structure: from the tip inward).
  std::vector<double> tension(mesh.num_elements() + 1, 0.0);
  for (int e = mesh.num_elements() - 1; e >= 0; --e)
    tension[e] = tension[e + 1] +
                 structure::element_tension_increment<double>(
                     mesh.elements[e], mesh.rotor, section::element_section<double>(model, design, e).mass);
  // Variable j of element e acts on K, M (Eq. 5) through element e's matrices and, through its mass,
  // on the tension of every element inboard: Φᵀ dK Φ = Φ_eᵀ dK_e Φ_e + (∂T/∂m_e dm_e) Σ_{e'<e} Φ_e'ᵀ
  // ∂K_e'/∂T Φ_e'. One Jet pass per element (its variables and its tension), root to tip, with the
  // inboard tension projections accumulated; no global matrix per variable.
  using J = Jet<kDir>;
  Projection KT{Eigen::MatrixXd::Zero(nm, ns), Eigen::VectorXd::Zero(nm)}, MT = KT;  // Σ_{e'<e}
  const double cb = std::cos(mesh.rotor.precone);
  s.dshapes.resize(nd);
  Block dK, dM;
  for (int e = 0; e < N; ++e) {
    Eigen::Matrix<J, Eigen::Dynamic, 1> De = design.cast<J>();
    for (int k = 0; k < section::kDesignPerElement; ++k) {
      const int j = section::kDesignPerElement * e + k;
      De[j] = J(design[j], k);
    }
    const auto& g = mesh.elements[e];
    const auto sec = section::element_section<J>(model, De, e);
    const auto em = structure::beam_element_matrices<J>(g, mesh.rotor, sec, J(tension[e + 1], kDir - 1));
    const auto dofs = mesh.element_free_dofs(e);
    const auto Pe = element_rows(Phi, dofs), PeS = element_rows(PhiS, dofs);
    auto directional = [&](int k) {
      for (int b = 0; b < kEl; ++b)
        for (int a = 0; a < kEl; ++a) dK(a, b) = em.K(a, b).v[k], dM(a, b) = em.M(a, b).v[k];
    };
    const double dT_dm = structure::element_tension_increment<double>(g, mesh.rotor, 1.0);
    const double r0 = mesh.rotor.hub_offset + g.x0 * cb, r1 = mesh.rotor.hub_offset + g.x1 * cb;
    for (int k = 0; k < section::kDesignPerElement; ++k) {
      const int j = section::kDesignPerElement * e + k;
      if (!wanted[j]) continue;
      directional(k);
      Projection Kp = project(dK, Pe, PeS), Mp = project(dM, Pe, PeS);
      const double dT = dT_dm * sec.mass.v[k];  // tension change of every element inboard
      Kp.S += dT * KT.S, Kp.d += dT * KT.d, Mp.S += dT * MT.S, Mp.d += dT * MT.d;
      // Eq. (7) for every mode: the diagonals of Φᵀ dK Φ and Φᵀ dM Φ.
      for (int i = 0; i < nm; ++i) {
        s.domega2(i, j) = Kp.d[i] - md.omega2[i] * Mp.d[i];
        s.dfrequency(i, j) = s.domega2(i, j) / (2.0 * std::sqrt(std::max(md.omega2[i], 1e-300)));
      }
      Eigen::MatrixXd dshape(n, ns);
      Eigen::VectorXd coef(nm);
      for (int c = 0; c < ns; ++c) {
        const int i = shape_modes[c];
        for (int q = 0; q < nm; ++q)
          coef[q] = q == i ? -0.5 * Mp.d[i]
                           : (Kp.S(q, c) - md.omega2[i] * Mp.S(q, c)) / (md.omega2[i] - md.omega2[q]);
        dshape.col(c).noalias() = Phi * coef;
      }
      s.dshapes[j] = std::move(dshape);
      // Eq. (6): I = Σ_e m_e ∫ r² dx.
      s.dautorotation_ratio[j] =
          sec.mass.v[k] * ((r1 * r1 * r1 - r0 * r0 * r0) / (3.0 * cb)) / baseline_inertia;
    }
    directional(kDir - 1);
    const Projection kt = project(dK, Pe, PeS), mt = project(dM, Pe, PeS);
    KT.S += kt.S, KT.d += kt.d, MT.S += mt.S, MT.d += mt.d;
  }
  return s;
}

}  // namespace rotoropt::sensitivity
