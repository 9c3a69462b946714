#include "rotoropt/sensitivity/structure_sensitivity.hpp"

#include <fmt/format.h>

#include <cmath>
#include <stdexcept>

#include "rotoropt/core/jet.hpp"

namespace rotoropt::sensitivity {

StructureSensitivity structure_sensitivity(const structure::BladeMesh& mesh,
                                           const section::SectionModel& model, const Eigen::VectorXd& design,
                                           const structure::StructureResult& structure,
                                           double baseline_inertia, const std::vector<int>& shape_modes,
                                           const std::vector<int>& variables) {
  const int nd = static_cast<int>(design.size()), n = mesh.free_dofs;
  const structure::RotatingModes& md = structure.modes;
  const Eigen::MatrixXd& Phi = md.shapes;
  const int nm = static_cast<int>(md.omega2.size());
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
  // One Jet pass per element for its six variables (each acts on its own section and, through the
  // centrifugal tension, on the elements inboard of it).
  using J6 = Jet<section::kDesignPerElement>;
  std::vector<Eigen::MatrixXd> dKs(nd), dMs(nd);
  Eigen::VectorXd dI(nd);
  for (int e = 0; e * section::kDesignPerElement < nd; ++e) {
    bool any = false;
    for (int k = 0; k < section::kDesignPerElement; ++k)
      any = any || wanted[section::kDesignPerElement * e + k];
    if (!any) continue;
    Eigen::Matrix<J6, Eigen::Dynamic, 1> De = design.cast<J6>();
    for (int k = 0; k < section::kDesignPerElement; ++k) {
      const int j = section::kDesignPerElement * e + k;
      De[j] = J6(design[j], k);
    }
    const auto sec = section::element_sections<J6>(model, De);
    const auto sm = structure::assemble_structure<J6>(mesh, sec);
    const J6 I = structure::autorotation_inertia<J6>(mesh, sec);
    for (int k = 0; k < section::kDesignPerElement; ++k) {
      const int j = section::kDesignPerElement * e + k;
      dKs[j].resize(n, n), dMs[j].resize(n, n);
      for (int a = 0; a < n; ++a)
        for (int b = 0; b < n; ++b) dKs[j](a, b) = sm.K(a, b).v[k], dMs[j](a, b) = sm.M(a, b).v[k];
      dI[j] = I.v[k];
    }
  }
  s.dK.resize(nd), s.dM.resize(nd), s.dshapes.resize(nd);
  for (int j = 0; j < nd; ++j) {
    if (!wanted[j]) continue;
    Eigen::MatrixXd dK = std::move(dKs[j]), dM = std::move(dMs[j]);
    dK = 0.5 * (dK + dK.transpose()).eval();  // rotating_modes solves with the symmetric parts
    dM = 0.5 * (dM + dM.transpose()).eval();
    // Eq. (7) for every mode at once: the diagonals of Φᵀ dK Φ and Φᵀ dM Φ.
    const Eigen::MatrixXd Kp = Phi.transpose() * dK * Phi, Mp = Phi.transpose() * dM * Phi;
    for (int i = 0; i < nm; ++i) {
      s.domega2(i, j) = Kp(i, i) - md.omega2[i] * Mp(i, i);
      s.dfrequency(i, j) = s.domega2(i, j) / (2.0 * std::sqrt(std::max(md.omega2[i], 1e-300)));
    }
    Eigen::MatrixXd dshape(n, shape_modes.size());
    for (std::size_t c = 0; c < shape_modes.size(); ++c) {
      const int i = shape_modes[c];
      Eigen::VectorXd coef(nm);
      for (int k = 0; k < nm; ++k)
        coef[k] =
            k == i ? -0.5 * Mp(i, i) : (Kp(k, i) - md.omega2[i] * Mp(k, i)) / (md.omega2[i] - md.omega2[k]);
      dshape.col(c) = Phi * coef;
    }
    s.dK[j] = std::move(dK);
    s.dM[j] = std::move(dM);
    s.dshapes[j] = std::move(dshape);
    s.dautorotation_ratio[j] = dI[j] / baseline_inertia;
  }
  return s;
}

}  // namespace rotoropt::sensitivity
