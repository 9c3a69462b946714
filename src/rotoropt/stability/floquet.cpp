#include "rotoropt/stability/floquet.hpp"

#include <Eigen/Dense>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include <fmt/format.h>

#include "rotoropt/core/assignment.hpp"
#include "rotoropt/core/contract.hpp"
#include "rotoropt/core/errors.hpp"
#include "rotoropt/stability/periodic_interpolation.hpp"

namespace rotoropt::stability {

namespace {
constexpr double kTwoPi = 2.0 * std::numbers::pi;
}  // namespace

const StabilityRoot* FloquetResult::find(const std::string& label) const {
  for (const auto& r : roots)
    if (r.label == label) return &r;
  return nullptr;
}

std::vector<int> stability_mode_selection(const structure::RotatingModes& modes, int stability_modes) {
  using structure::Motion;
  return response::select_modes(modes, stability_modes, {Motion::lag, Motion::flap, Motion::torsion});
}

PerturbationModel::PerturbationModel(const response::BladeModel& response_model,
                                     const structure::BladeMesh& mesh, const structure::RotatingModes& modes,
                                     const response::PeriodicResponse& response, int stability_modes)
    : model_(response_model), harmonics_(response.harmonics), controls_(response.trim.controls()) {
  const std::vector<int> wanted = stability_mode_selection(modes, stability_modes);
  std::vector<int> all = response_model.basis.index;
  response_modes_ = static_cast<int>(all.size());
  if (harmonics_.rows() != response_modes_ || harmonics_.cols() < 1)
    throw std::invalid_argument(fmt::format(
        "PerturbationModel: the response has {} modal rows of harmonics, the blade model {} modes",
        harmonics_.rows(), response_modes_));
  for (int k : wanted)
    if (std::find(all.begin(), all.end(), k) == all.end()) all.push_back(k);
  if (static_cast<int>(all.size()) != response_modes_)
    model_.basis = response::make_modal_basis(mesh, modes, all);
  for (int k : wanted) {
    rows_.push_back(static_cast<int>(std::find(all.begin(), all.end(), k) - all.begin()));
    labels_.push_back(modes.info[k].label);
  }
  omega_.resize(rows_.size());
  for (std::size_t i = 0; i < rows_.size(); ++i)
    omega_[i] = std::sqrt(std::max(modes.omega2[wanted[i]], 0.0));
}

PerturbationMatrices PerturbationModel::at(double psi) const {
  Eigen::VectorXd p, pd, pdd;
  response::harmonic_state(harmonics_, psi, p, pd, pdd);
  const int m = model_.basis.modes;
  Eigen::VectorXd P = Eigen::VectorXd::Zero(m), Pd = P, Pdd = P;
  P.head(response_modes_) = p, Pd.head(response_modes_) = pd, Pdd.head(response_modes_) = pdd;
  response::ModalTangent t = response::modal_tangent(model_, P, Pd, Pdd, controls_, psi, rows_);
  return PerturbationMatrices{std::move(t.M), std::move(t.C), std::move(t.K)};
}

Eigen::MatrixXd PerturbationModel::state_matrix(double psi) const {
  return stability::state_matrix(at(psi));
}

Eigen::MatrixXd state_matrix(const PerturbationMatrices& pm) {
  const int n = static_cast<int>(pm.M.rows());
  const Eigen::PartialPivLU<Eigen::MatrixXd> lu(pm.M);
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(2 * n, 2 * n);
  A.topRightCorner(n, n).setIdentity();
  A.bottomLeftCorner(n, n) = -lu.solve(pm.K);
  A.bottomRightCorner(n, n) = -lu.solve(pm.C);
  return A;
}

MagnusPropagation propagate(const PerturbationModel& pm, int steps) {
  return magnus_propagate([&](double psi) { return pm.state_matrix(psi); }, steps);
}

Eigen::MatrixXd transition_matrix(const PerturbationModel& pm, int steps) {
  return propagate(pm, steps).transition;
}

std::vector<PerturbationMatrices> sample_matrices(const PerturbationModel& pm, int samples) {
  ROTOROPT_DEMAND(samples >= 1);
  std::vector<PerturbationMatrices> out;
  out.reserve(samples);
  for (int i = 0; i < samples; ++i) out.push_back(pm.at(sample_azimuth(samples, i)));
  return out;
}

PerturbationMatrices interpolate_matrices(const std::vector<PerturbationMatrices>& samples, double psi) {
  const Eigen::VectorXd w = periodic_interpolation_weights(static_cast<int>(samples.size()), psi);
  PerturbationMatrices out{w[0] * samples[0].M, w[0] * samples[0].C, w[0] * samples[0].K};
  for (std::size_t i = 1; i < samples.size(); ++i)
    out.M += w[i] * samples[i].M, out.C += w[i] * samples[i].C, out.K += w[i] * samples[i].K;
  return out;
}

FloquetResult floquet_stability(const PerturbationModel& pm, const StabilitySettings& settings) {
  std::vector<PerturbationMatrices> samples = sample_matrices(pm, settings.samples);
  MagnusPropagation prop = magnus_propagate(
      [&](double psi) { return state_matrix(interpolate_matrices(samples, psi)); }, settings.steps);
  FloquetResult out = floquet_roots(pm, std::move(prop));
  out.samples = std::move(samples);
  return out;
}

FloquetResult floquet_roots(const PerturbationModel& pm, MagnusPropagation propagation) {
  FloquetResult out;
  const int n = pm.size();
  out.labels = pm.labels();
  out.omega = pm.omega();
  out.steps = static_cast<int>(propagation.steps.size());
  out.propagation = std::move(propagation);
  out.transition = out.propagation.transition;
  if (!out.transition.allFinite()) throw ConvergenceError("Floquet stability: non-finite transition matrix");
  Eigen::EigenSolver<Eigen::MatrixXd> es(out.transition);
  // Without this check a failed QR iteration leaves eigenvalues() and eigenvectors() uninitialised.
  if (es.info() != Eigen::Success)
    throw ConvergenceError("Floquet stability: eigen-solution of the transition matrix did not converge");
  out.multipliers = es.eigenvalues();
  out.right = es.eigenvectors();
  out.left = out.right.inverse().transpose();  // rows of X⁻¹: y_kᵀ x_j = δ_kj
  if (!out.multipliers.allFinite() || !out.right.allFinite())
    throw ConvergenceError("Floquet stability: non-finite multipliers or eigenvectors");
  if (!out.left.allFinite())
    throw ConvergenceError("Floquet stability: defective transition matrix (singular eigenvector matrix)");
  for (int k = 0; k < 2 * n; ++k)
    if (!(std::abs(out.multipliers[k]) > 0.0))  // α = ln|λ| / 2π = −∞
      throw ConvergenceError(fmt::format("Floquet stability: zero multiplier (root {} of {})", k + 1, 2 * n));

  // Candidate roots: one of each complex-conjugate pair (Im λ > 0) and every real multiplier.
  std::vector<int> cand;
  for (int k = 0; k < 2 * n; ++k)
    if (out.multipliers[k].imag() >= -1e-12 * std::abs(out.multipliers[k])) cand.push_back(k);
  // Modal share of each candidate's eigenvector: ω_j² |δp_j|² + |δṗ_j|², normalised.
  Eigen::MatrixXd share(n, cand.size());
  for (std::size_t c = 0; c < cand.size(); ++c) {
    const Eigen::VectorXcd x = out.right.col(cand[c]);
    double total = 0.0;
    for (int j = 0; j < n; ++j) {
      const double w2 = std::max(out.omega[j] * out.omega[j], 1e-2);
      share(j, c) = w2 * std::norm(x[j]) + std::norm(x[n + j]);
      total += share(j, c);
    }
    if (!(total > 0.0) || !std::isfinite(total))
      throw ConvergenceError(
          fmt::format("Floquet stability: non-finite modal share of multiplier {}", cand[c] + 1));
    share.col(c) /= total;
  }
  Eigen::MatrixXd cost = -share;
  for (std::size_t c = 0; c < cand.size(); ++c)  // tie-break toward the less damped root
    cost.col(c).array() -= 1e-9 * std::log(std::abs(out.multipliers[cand[c]]));
  // One candidate per conjugate pair plus every real multiplier: at least n of the 2n (exact pairs).
  if (static_cast<int>(cand.size()) < n)
    throw ConvergenceError(fmt::format("Floquet stability: {} candidate roots for {} modes", cand.size(), n));
  std::vector<int> match = solve_assignment(cost);
  // A mode locked to a multiple of 1/2 rev has two real multipliers: report the less damped one
  // (the constraint-critical root) of the pair its eigenvectors share.
  std::vector<bool> taken(cand.size(), false);
  for (int j = 0; j < n; ++j) taken[match[j]] = true;
  for (int j = 0; j < n; ++j) {
    const auto is_real = [&](int c) {
      return std::abs(out.multipliers[cand[c]].imag()) <= 1e-12 * std::abs(out.multipliers[cand[c]]);
    };
    if (!is_real(match[j])) continue;
    int best = -1;
    for (std::size_t c = 0; c < cand.size(); ++c)
      if (!taken[c] && is_real(static_cast<int>(c)) && (best < 0 || share(j, c) > share(j, best)))
        best = static_cast<int>(c);
    if (best >= 0 && share(j, best) > 0.5 * share(j, match[j]) &&
        std::abs(out.multipliers[cand[best]]) > std::abs(out.multipliers[cand[match[j]]])) {
      taken[match[j]] = false;
      taken[best] = true;
      match[j] = best;
    }
  }
  for (int j = 0; j < n; ++j) {
    StabilityRoot r;
    r.label = out.labels[j];
    r.eigen_index = cand[match[j]];
    r.multiplier = out.multipliers[r.eigen_index];
    r.real = std::log(std::abs(r.multiplier)) / kTwoPi;
    // ω = ±|arg λ| / 2π + n, the candidate nearest the mode's rotating frequency.
    // The nearest k is round(ω ∓ θ); its neighbours cover the w ≥ 0 restriction (no loop up to ω).
    const double theta = std::abs(std::arg(r.multiplier)) / kTwoPi;
    double best = 1e300;
    for (double sign : {1.0, -1.0}) {
      const double k0 = std::round(out.omega[j] - sign * theta);
      for (double k = k0 - 1.0; k <= k0 + 1.0; k += 1.0) {
        const double w = sign * theta + k;
        if (w >= 0 && std::abs(w - out.omega[j]) < std::abs(best - out.omega[j])) best = w;
      }
    }
    r.imag = best;
    const double mag = std::hypot(r.real, r.imag);
    r.damping_ratio = mag > 0.0 ? -r.real / mag : 0.0;  // a root at s = 0: neutral
    out.roots.push_back(r);
  }
  return out;
}

}  // namespace rotoropt::stability
