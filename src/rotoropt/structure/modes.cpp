#include "rotoropt/structure/modes.hpp"

#include <fmt/format.h>
#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>
#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "rotoropt/core/assignment.hpp"
#include "rotoropt/core/errors.hpp"

namespace rotoropt::structure {

char motion_letter(Motion m) {
  switch (m) {
    case Motion::lag:
      return 'L';
    case Motion::flap:
      return 'F';
    case Motion::torsion:
      return 'T';
    default:
      return 'A';
  }
}

int RotatingModes::find(const std::string& label) const {
  for (std::size_t i = 0; i < info.size(); ++i)
    if (info[i].label == label) return static_cast<int>(i);
  return -1;
}

namespace {

// Eq. (5). A failed or non-finite solution is a ConvergenceError naming the stage (exit 3): the
// inputs were finite (checked by the caller), so the numbers overflowed or M is not definite.
Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> solve_generalized(const Eigen::MatrixXd& K,
                                                                            const Eigen::MatrixXd& M,
                                                                            const char* what) {
  // Eigen's solver does not report a failed Cholesky factorisation of M; an indefinite M (a section
  // whose inertia about its c.g. is negative) would otherwise give meaningless modes.
  if (Eigen::LLT<Eigen::MatrixXd>(M).info() != Eigen::Success)
    throw ConvergenceError(fmt::format(
        "rotating modes: {} eigen-solution failed: the mass matrix is not positive definite to working "
        "precision (largest |M| {:.3e}, largest |K| {:.3e})",
        what, M.cwiseAbs().maxCoeff(), K.cwiseAbs().maxCoeff()));
  Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> es(K, M,
                                                               Eigen::ComputeEigenvectors | Eigen::Ax_lBx);
  if (es.info() != Eigen::Success)
    throw ConvergenceError(fmt::format(
        "rotating modes: {} eigen-solution failed: the mass matrix is not positive definite to working "
        "precision (largest |M| {:.3e}, largest |K| {:.3e})",
        what, M.cwiseAbs().maxCoeff(), K.cwiseAbs().maxCoeff()));
  if (!es.eigenvalues().allFinite() || !es.eigenvectors().allFinite())
    throw ConvergenceError(fmt::format(
        "rotating modes: non-finite {} eigen-solution (overflow: largest |M| {:.3e}, largest |K| {:.3e})",
        what, M.cwiseAbs().maxCoeff(), K.cwiseAbs().maxCoeff()));
  return es;
}

// The dense solver's eigenvectors carry an absolute error of about ε λ_max / gap: on fine meshes, where
// the axial and torsion modes reach ω² ~ 1e9 (50 elements), 1e-7 in the low modes, which then are a
// noisy function of the design (docs/model.md §2, "Eigen-solution"). One step of subspace iteration,
// X = (K + M)⁻¹ M Φ_s on the lowest s modes, and the Rayleigh–Ritz solution in span X remove the error
// components along the stiff modes (each reduced by (ω_i² + 1)/(ω_j² + 1)); the lowest s/2 modes are
// replaced, the upper half of the subspace only serves their convergence. Signs follow the dense solver.
// Measured on the 50-element blade: dφ_1F/dm_ns by central differences at steps 1e-6, 1e-7, 1e-8 gives
// 0.313, 0.493, 6.82 with the dense modes (noise 1.4e-7), 0.2958, 0.2957, 0.2968 refined.
constexpr int kRefinedModes = 24;
void refine_lowest_modes(const Eigen::MatrixXd& K, const Eigen::MatrixXd& M,
                         const Eigen::SparseMatrix<double>& Ms, RotatingModes& m) {
  // Only where the dense solve's error matters: a mesh with many more DOFs than the subspace (λ_max
  // grows as the fourth power of the element count); on coarse meshes the subspace would be the whole
  // space and the Ritz problem as noisy as the dense one.
  if (K.rows() < 4 * kRefinedModes) return;
  const int n = static_cast<int>(K.rows());
  const int sub = std::min(n, 2 * kRefinedModes), keep = std::min(n, kRefinedModes);
  // K + M is banded like K and M: a sparse Cholesky factorization.
  const Eigen::SparseMatrix<double> KM = (K + M).sparseView();
  const Eigen::SimplicialLLT<Eigen::SparseMatrix<double>> llt(KM);
  if (llt.info() != Eigen::Success) return;  // K + M indefinite: the divergence test reports it
  // K X from (K + M) X = M Φ_s, not by a product with K: XᵀKX formed directly would carry an absolute
  // error of ε ‖K‖ (the stiff modes' scale), the very error this removes.
  // Products with M go sparse (M is banded): O(nnz n), not O(n³).
  const Eigen::MatrixXd MPhi = Ms * m.shapes.leftCols(sub);
  Eigen::MatrixXd X = llt.solve(MPhi);
  Eigen::MatrixXd MX = Ms * X;
  Eigen::MatrixXd KX = MPhi - MX;
  // Each column M-normalised (the solve shrinks mode j by 1/(ω_j² + 1)): a well-conditioned Ritz problem.
  for (int j = 0; j < sub; ++j) {
    const double s = 1.0 / std::sqrt(X.col(j).dot(MX.col(j)));
    X.col(j) *= s, MX.col(j) *= s, KX.col(j) *= s;
  }
  const Eigen::MatrixXd Kr = X.transpose() * KX, Mr = X.transpose() * MX;
  const Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> rr(
      0.5 * (Kr + Kr.transpose()), 0.5 * (Mr + Mr.transpose()), Eigen::ComputeEigenvectors | Eigen::Ax_lBx);
  if (rr.info() != Eigen::Success || !rr.eigenvectors().allFinite()) return;
  const Eigen::MatrixXd Y = X * rr.eigenvectors().leftCols(keep);
  const Eigen::MatrixXd overlap = m.shapes.leftCols(keep).transpose() * (Ms * Y);
  for (int i = 0; i < keep; ++i) {
    m.shapes.col(i) = overlap(i, i) < 0.0 ? Eigen::VectorXd(-Y.col(i)) : Eigen::VectorXd(Y.col(i));
    m.omega2[i] = rr.eigenvalues()[i];
  }
  // The other modes M-orthogonal to the refined ones again (the sensitivities' modal expansion uses the
  // complete set: structure_sensitivity.hpp), and M-normalised.
  if (keep < n) {
    auto low = m.shapes.leftCols(keep);
    auto high = m.shapes.rightCols(n - keep);
    const Eigen::MatrixXd C = (Ms * low).transpose() * high;
    high.noalias() -= low * C;
    const Eigen::MatrixXd Mh = Ms * high;
    for (int k = 0; k < n - keep; ++k) high.col(k) /= std::sqrt(high.col(k).dot(Mh.col(k)));
  }
}

// The first element (1-based) that carries a non-finite entry of A, or 0.
int nonfinite_element(const BladeMesh& mesh, const Eigen::MatrixXd& A) {
  for (int e = 0; e < mesh.num_elements(); ++e) {
    const auto dofs = mesh.element_free_dofs(e);
    for (int i : dofs)
      for (int j : dofs)
        if (i >= 0 && j >= 0 && !std::isfinite(A(i, j))) return e + 1;
  }
  return 0;
}

}  // namespace

RotatingModes rotating_modes(const BladeMesh& mesh, const StructuralMatrices<double>& sm) {
  const int n = mesh.free_dofs;
  const Eigen::MatrixXd K = 0.5 * (sm.K + sm.K.transpose());
  const Eigen::MatrixXd M = 0.5 * (sm.M + sm.M.transpose());
  for (const auto& [A, name] : {std::pair{&K, "stiffness"}, std::pair{&M, "mass"}})
    if (!A->allFinite()) {
      const int e = nonfinite_element(mesh, *A);
      throw ConvergenceError(e > 0 ? fmt::format("rotating modes: non-finite {} at element {}", name, e)
                                   : fmt::format("rotating modes: non-finite {} at the root springs", name));
    }
  const auto es = solve_generalized(K, M, "coupled");
  RotatingModes out;
  out.omega2 = es.eigenvalues();
  // ω² < 0 beyond round-off (Eq. 5 noise is ~ε cond(M) max|ω²|, docs/model.md) is a static divergence of
  // the rotating blade: no response or stability analysis exists about it, and no frequency to print.
  const double noise = 1e-9 * std::max(1.0, out.omega2.cwiseAbs().maxCoeff());
  if (out.omega2[0] < -noise)
    throw ConvergenceError(fmt::format(
        "rotating modes: the rotating blade is statically divergent (lowest omega^2 = {:.4e} /rev^2 < 0)",
        out.omega2[0]));
  out.shapes = es.eigenvectors();  // M-normalised by the solver
  // M is banded (element couplings only), so products with it go sparse: O(nnz n), not O(n³).
  const Eigen::SparseMatrix<double> Ms = M.sparseView();
  refine_lowest_modes(K, M, Ms, out);
  const Eigen::MatrixXd MPhi = Ms * out.shapes;  // (Φᵀ M)ᵀ, M symmetric

  // Uncoupled families: the eigenvectors of the diagonal blocks of each motion type. The mass-weighted
  // overlap of each coupled mode with each uncoupled parent, Φᵀ M Ψ, is formed block by block, since
  // each parent ψ lives on its own family's DOFs only.
  Eigen::MatrixXd cost(n, n);  // −overlap, formed in place (a fresh n² buffer costs page faults)
  std::vector<Motion> parent_motion;
  int col = 0;
  for (int t = 0; t < 4; ++t) {
    std::vector<int> idx;
    for (int d = 0; d < n; ++d)
      if (static_cast<int>(mesh.free_motion[d]) == t) idx.push_back(d);
    if (idx.empty()) continue;
    const int k = static_cast<int>(idx.size());
    Eigen::MatrixXd Kb(k, k), Mb(k, k), MPhi_b(k, n);
    for (int i = 0; i < k; ++i) {
      for (int j = 0; j < k; ++j) Kb(i, j) = K(idx[i], idx[j]), Mb(i, j) = M(idx[i], idx[j]);
      MPhi_b.row(i) = MPhi.row(idx[i]);
    }
    const auto eb = solve_generalized(Kb, Mb, "uncoupled");
    cost.middleCols(col, k) = -(MPhi_b.transpose() * eb.eigenvectors()).array().square();
    col += k;
    parent_motion.insert(parent_motion.end(), k, static_cast<Motion>(t));
  }
  // Maximise the total overlap.
  const std::vector<int> match = solve_assignment(cost);

  // Kinetic energy by family: Σ_{d,e in family} φ_d M_de φ_e, from M's same-family entries.
  std::vector<Eigen::Triplet<double>> same;
  same.reserve(Ms.nonZeros());
  for (int j = 0; j < Ms.outerSize(); ++j)
    for (Eigen::SparseMatrix<double>::InnerIterator it(Ms, j); it; ++it)
      if (mesh.free_motion[it.row()] == mesh.free_motion[it.col()])
        same.emplace_back(static_cast<int>(it.row()), static_cast<int>(it.col()), it.value());
  Eigen::SparseMatrix<double> Mfam(n, n);
  Mfam.setFromTriplets(same.begin(), same.end());

  out.info.resize(n);
  std::array<int, 4> count{};
  Eigen::VectorXd Mphi(n);
  for (int i = 0; i < n; ++i) {
    ModeInfo& mi = out.info[i];
    mi.motion = parent_motion[match[i]];
    mi.order = ++count[static_cast<int>(mi.motion)];  // ascending frequency within the family
    mi.label = fmt::format("{}{}", mi.order, motion_letter(mi.motion));
    const double w2 = out.omega2[i];
    mi.per_rev = std::sqrt(std::max(w2, 0.0));  // |ω²| < noise here: a rigid-body mode, 0
    Mphi.noalias() = Mfam * out.shapes.col(i);
    double total = 0.0;
    for (int d = 0; d < n; ++d)
      mi.energy_fraction[static_cast<int>(mesh.free_motion[d])] += out.shapes(d, i) * Mphi[d];
    for (double f : mi.energy_fraction) total += f;
    if (!(total > 0.0) || !std::isfinite(total))
      throw ConvergenceError(fmt::format("rotating modes: non-finite kinetic energy of mode {}", mi.label));
    for (double& f : mi.energy_fraction) f /= total;
  }
  return out;
}

}  // namespace rotoropt::structure

namespace rotoropt::structure {

StructureResult analyze_structure(const BladeMesh& mesh,
                                  const std::vector<section::SectionProperties<double>>& sec) {
  StructureResult r;
  r.matrices = assemble_structure<double>(mesh, sec);
  r.modes = rotating_modes(mesh, r.matrices);
  r.autorotation_inertia = autorotation_inertia<double>(mesh, sec);
  return r;
}

}  // namespace rotoropt::structure
