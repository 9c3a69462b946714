// Multiblade Floquet stability (docs/model.md §7, "Multiblade coordinates"): the N_b identical blades of
// the blade-frame stage, each at its own azimuth ψ_m = ψ + 2π(m−1)/N_b, plus optional fixed-frame
// states ν (n_f of them, e.g. dynamic inflow) that couple every blade:
//
//   blade m:       M(ψ_m) δp̈_m + C(ψ_m) δṗ_m + K(ψ_m) δp_m + B_ν(ψ_m) δν = 0                    (MB-1)
//   fixed states:  M_f δν̇ + D_f δν = Σ_m [F_p(ψ_m) δp_m + F_v(ψ_m) δṗ_m + F_a(ψ_m) δp̈_m + F_ν(ψ_m) δν]
//
// The first-order system X = (δp_1 … δp_Nb, δṗ_1 … δṗ_Nb, δν) is periodic with T_p = 2π/N_b up to the
// relabelling of the blades. Its transition matrix Φ(T_p, 0) is integrated by the blade-frame Magnus
// scheme with S/N_b steps (S the blade-frame steps: the Magnus points are the blade-frame ones; when
// N_b does not divide S, ⌈S/N_b⌉ steps). The multiblade monodromy (MB-2)
//   Φ_MB = D 𝒯(T_p)⁻¹ Φ(T_p, 0) 𝒯(0),  𝒯(ψ) = [[T, 0, 0], [Ṫ, T, 0], [0, 0, I]],
// with T(ψ) the Coleman matrix (δp_m = Σ_k T_mk(ψ) q_k, q = collective, 1c, 1s, …, differential) and
// D = −1 on the differential coordinate (even N_b; the relabelled blades' (−1)^m), gives the exponents
// s = ln λ / T_p. Without fixed states (n_f = 0) the blades decouple: Φ(T_p, 0) is
// block diagonal, each block the product of the blade-frame Magnus steps over that blade's N_b-th of
// the revolution (no new exponentials); with n_f > 0 the dense 2nN_b + n_f system is integrated.
#pragma once

#include <Eigen/Core>
#include <complex>
#include <functional>
#include <string>
#include <vector>

#include "rotoropt/stability/floquet.hpp"

namespace rotoropt::stability {

// The coupling blocks of (MB-1) at one blade azimuth ψ_m.
struct FixedFrameCoupling {
  Eigen::MatrixXd B_nu;           // n × n_f: the fixed states in the blade equations
  Eigen::MatrixXd F_p, F_v, F_a;  // n_f × n: the blade's displacement, velocity, acceleration
  Eigen::MatrixXd F_nu;           // n_f × n_f: the fixed states through this blade
};

// The fixed-frame states of (MB-1). n_f = labels.size(); n_f = 0: none (the default).
struct FixedFrameStates {
  std::vector<std::string> labels;  // e.g. "lambda0", "lambdas", "lambdac"
  Eigen::MatrixXd mass, damping;    // M_f, D_f (n_f × n_f), constant
  // The coupling at a blade azimuth: `coupling` when set, otherwise `samples` at the blade-frame
  // azimuths ψ_i = 2π i / N (the same N as M, C, K), interpolated as they are.
  std::function<FixedFrameCoupling(double)> coupling;
  std::vector<FixedFrameCoupling> samples;
  int size() const { return static_cast<int>(labels.size()); }
};

struct MultibladeSettings {
  int blades = 4;      // N_b ≥ 1
  bool dense = false;  // force the dense path even when n_f = 0 (tests)
};

// A multiblade root: the blade mode it continues (`label`, e.g. "1L") and its multiblade type, or a
// fixed state (`label` its name, `multiblade` "fixed"). α = ln|λ| / T_p, ω per rev in the fixed frame:
// collective and differential near the mode's ω, progressive near ω + n, regressive near ω − n
// (negative when ω < n: the whirl then turns with the rotor at n − ω); fixed states ω ≥ 0.
struct MultibladeRoot {
  std::string label;
  std::string multiblade;  // "collective" | "progressive" | "regressive" | "differential" | "fixed"
  int harmonic = 0;        // n of a progressive or regressive root, else 0
  int mode = -1;           // index in `labels` of the blade mode, −1 for a fixed state
  double real = 0.0, imag = 0.0, damping_ratio = 0.0;
  std::complex<double> multiplier;  // λ, eigenvalue of Φ_MB (the member of its pair that ω is of)
  int eigen_index = -1;             // column in `right`
};

struct MultibladeResult {
  int blades = 0;
  double period = 0.0;                    // T_p = 2π / N_b
  int steps = 0;                          // Magnus steps over T_p
  bool dense = false;                     // the dense path was taken
  std::vector<std::string> labels;        // blade modes
  Eigen::VectorXd omega;                  // their rotating frequencies, per rev
  std::vector<std::string> fixed_labels;  // fixed states
  Eigen::MatrixXd transition;             // Φ(T_p, 0) in blade coordinates
  // The Magnus steps over T_p in the scaled azimuth τ = N_b ψ (A/N_b, h in τ), for the sensitivities:
  // the dense path's one propagation, or the blockwise path's one per blade when it does not reuse
  // the blade-frame steps (empty when it does: blade b's are then steps [b S/N_b, (b+1) S/N_b)).
  std::vector<MagnusPropagation> propagation;
  Eigen::MatrixXd monodromy;  // Φ_MB (MB-2), D included
  Eigen::VectorXcd multipliers;
  Eigen::MatrixXcd right;  // eigenvectors of Φ_MB (multiblade coordinates)
  // N_b roots per blade mode (mode by mode; collective, 1 progressive, 1 regressive, …, differential),
  // then one per fixed state.
  std::vector<MultibladeRoot> roots;
  const MultibladeRoot* find(const std::string& label, const std::string& multiblade, int harmonic = 0) const;
};

// "collective", "1 progressive", … (harmonic named for N_b ≥ 5), "fixed".
std::string multiblade_name(const MultibladeRoot& r, int blades);
// The root's name in the functions and the sweep's columns: "<label>_<type>[n]" (n for N_b ≥ 5), a
// fixed state by its label ("1L_regressive", "2F_progressive2", "lambda0").
std::string multiblade_root_name(const std::string& label, const std::string& multiblade, int harmonic,
                                 int blades);

// The Coleman matrix T(ψ) (N_b n × N_b n, rows blade by blade, columns coordinate by coordinate, mode
// fastest) and its derivative Ṫ = dT/dψ; and 𝒯(ψ) of (MB-2) with n_f fixed states.
Eigen::MatrixXd coleman_matrix(int blades, int modes, double psi, bool derivative = false);
Eigen::MatrixXd multiblade_transform(int blades, int modes, int fixed, double psi);

// The multiblade stage from a blade-frame result (its samples of M, C, K, its steps, and, for the
// blockwise path, its Magnus steps when `blade.propagation` holds them). ConvergenceError as
// floquet_roots; std::invalid_argument for mis-sized fixed-state blocks or no samples.
MultibladeResult multiblade_stability(const FloquetResult& blade, const MultibladeSettings& settings,
                                      const FixedFrameStates& fixed = {});

}  // namespace rotoropt::stability
