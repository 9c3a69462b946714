// Stability stage (docs/model.md §7): Floquet analysis of the blade perturbation equations linearized
// about the trimmed periodic response, controls and inflow frozen.
//
//   M(ψ) δp̈ + C(ψ) δṗ + K(ψ) δp = 0,  M = ∂r/∂p̈, C = ∂r/∂ṗ, K = ∂r/∂p   (the exact tangent of the
// response's modal residual, restricted to the stability modes: 2L, 2F, 2T by default). In state
// form x = (δp, δṗ), x' = A(ψ) x. M, C, K are evaluated exactly at N equispaced azimuths (`samples`) and
// interpolated trigonometrically (periodic_interpolation.hpp) to the Magnus points; the transition
// matrix Φ(2π, 0) is integrated by the fourth-order Magnus method with two Gauss points per step
// (stability/magnus.hpp, kept per step for Eq. 10-12),
//   Ω = h/2 (A₁ + A₂) + (√3/12) h² (A₂ A₁ − A₁ A₂),  Φ ← exp(Ω) Φ,
// which is exact for constant A and whose error comes only from the variation of A over a step. The
// defaults (24 samples, 64 steps) keep every root within 1e-6 per rev of the converged value
// (docs/model.md, "Stability": the convergence study).
// Characteristic exponents s = ln λ / T, α = ln|λ| / T (Eq. 2), T = 2π; the frequency is
// arg λ / T + n with the integer n that puts it nearest the rotating frequency of the mode the root
// continues. Left eigenvectors are normalised so that yᵀ x = 1 (for Eq. 10).
#pragma once

#include <Eigen/Core>
#include <complex>
#include <string>
#include <vector>

#include "rotoropt/response/modal_residual.hpp"
#include "rotoropt/response/periodic_response.hpp"
#include "rotoropt/stability/magnus.hpp"
#include "rotoropt/structure/blade_structure.hpp"
#include "rotoropt/structure/modes.hpp"

namespace rotoropt::stability {

struct StabilitySettings {
  int modes = 6;     // stability modes, lag, flap and torsion families in turn
  int steps = 64;    // Magnus steps over one revolution
  int samples = 24;  // azimuths at which M, C, K are evaluated exactly
};

// The periodic coefficient matrices at azimuth ψ.
struct PerturbationMatrices {
  Eigen::MatrixXd M, C, K;
};

struct StabilityRoot {
  std::string label;                // the mode the root continues: 1L, 1F, 1T, ...
  double real = 0.0;                // α = ln|λ| / 2π, per rev (negative: damped)
  double imag = 0.0;                // ω, per rev, ambiguity resolved
  double damping_ratio = 0.0;       // ζ = −α / √(α² + ω²)
  std::complex<double> multiplier;  // λ, eigenvalue of Φ(2π, 0)
  int eigen_index = -1;             // column in `right` / `left`
};

struct FloquetResult {
  std::vector<std::string> labels;            // stability modes, in order of the perturbation coordinates
  Eigen::VectorXd omega;                      // their rotating frequencies, per rev
  Eigen::MatrixXd transition;                 // Φ(2π, 0), 2n × 2n
  std::vector<PerturbationMatrices> samples;  // M, C, K at ψ_i = 2π i / N (sample_azimuth)
  MagnusPropagation propagation;              // the Magnus steps that gave Φ (A₁, A₂, Ω, exp Ω each)
  Eigen::VectorXcd multipliers;
  Eigen::MatrixXcd right, left;      // columns x_k, y_k with y_kᵀ x_k = 1
  std::vector<StabilityRoot> roots;  // one per stability mode, in label order of `labels`
  int steps = 0;
  const StabilityRoot* find(const std::string& label) const;
};

// Holds by value what it needs of the response (its harmonic content and controls), so it stays
// valid when the response or the Analysis holding it is moved or destroyed.
class PerturbationModel {
 public:
  PerturbationModel(const response::BladeModel& response_model, const structure::BladeMesh& mesh,
                    const structure::RotatingModes& modes, const response::PeriodicResponse& response,
                    int stability_modes);
  PerturbationMatrices at(double psi) const;
  Eigen::MatrixXd state_matrix(double psi) const;  // A(ψ)
  const std::vector<std::string>& labels() const { return labels_; }
  const Eigen::VectorXd& omega() const { return omega_; }
  int size() const { return static_cast<int>(labels_.size()); }
  // What the sensitivity stage needs of the base state and the basis (floquet_sensitivity.hpp).
  const response::BladeModel& model() const { return model_; }
  const Eigen::MatrixXd& harmonics() const { return harmonics_; }
  const Eigen::Matrix<double, response::kControls, 1>& controls() const { return controls_; }
  const std::vector<int>& rows() const { return rows_; }
  int response_modes() const { return response_modes_; }

 private:
  response::BladeModel model_;  // basis: response modes, then any extra stability modes
  Eigen::MatrixXd harmonics_;   // the response's harmonic content (base state), by value
  Eigen::Matrix<double, response::kControls, 1> controls_;
  std::vector<int> rows_;  // stability modes within model_'s basis
  int response_modes_ = 0;
  std::vector<std::string> labels_;
  Eigen::VectorXd omega_;
};

// The stability modes of a case asking for `stability_modes` of them: the lag, flap and torsion modes in
// turn (response::select_modes), as indices into `modes`. The one rule the Floquet stage, its
// sensitivities, the function names and the commands use.
std::vector<int> stability_mode_selection(const structure::RotatingModes& modes, int stability_modes);

// A = [0 I; −M⁻¹K −M⁻¹C] of given blocks.
Eigen::MatrixXd state_matrix(const PerturbationMatrices& pm);

// M, C, K at the N sample azimuths, and their trigonometric interpolation at ψ.
std::vector<PerturbationMatrices> sample_matrices(const PerturbationModel& pm, int samples);
PerturbationMatrices interpolate_matrices(const std::vector<PerturbationMatrices>& samples, double psi);

// Φ(2π, 0) of the perturbation equations by magnus_propagate with A(ψ) evaluated exactly at every
// Magnus point (the reference of the convergence tests), with every step kept; and Φ alone.
MagnusPropagation propagate(const PerturbationModel& pm, int steps);
Eigen::MatrixXd transition_matrix(const PerturbationModel& pm, int steps);

// The stability stage: samples, interpolated propagation, then floquet_roots.
FloquetResult floquet_stability(const PerturbationModel& pm, const StabilitySettings& settings);

// The multipliers, eigenvectors and identified roots of a given propagation (result.samples empty).
FloquetResult floquet_roots(const PerturbationModel& pm, MagnusPropagation propagation);

}  // namespace rotoropt::stability
