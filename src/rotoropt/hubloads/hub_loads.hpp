// Hub loads stage (docs/model.md, "Hub loads"): force summation of the converged periodic response.
// The blade's root loads F(ψ) (inertial plus aerodynamic loads integrated along the span) are turned
// to the hub-fixed frame (Eq. 9) and summed over the N_b identical blades, so that only pN_b/rev
// survives: H(ψ) = Σ_m T(ψ_m) F(ψ_m) has mean N_b ⟨T F⟩ and N_b/rev harmonic N_b × (the N_b/rev
// harmonic of one blade's T(ψ) F(ψ)). Two different quadratures, neither exact (the integrands
// are not polynomials in ψ): the mean is the one the trim balanced, Gauss quadrature (order + 1
// points per time element) of the time-element solution inside response::coupled_system; the
// N_b/rev harmonics sample the response's projected harmonic content uniformly. The Gauss-point
// sums' own 4/rev is not converged at 6 quintic elements (F_Z 6 % low, docs/model.md).
#pragma once

#include <Eigen/Core>
#include <vector>

#include "rotoropt/response/modal_residual.hpp"
#include "rotoropt/response/periodic_response.hpp"

namespace rotoropt::hubloads {

using response::Vector6;

struct HubLoads {
  Vector6 mean = Vector6::Zero();    // F_X, F_Y, F_Z, M_X, M_Y, M_Z in H, nondimensional (§1)
  Vector6 cos_Nb = Vector6::Zero();  // N_b/rev cosine and sine parts
  Vector6 sin_Nb = Vector6::Zero();
  Vector6 amplitude_Nb = Vector6::Zero();  // √(cos² + sin²): the "4P" hub loads of Table 6
  double objective = 0.0;                  // Eq. (22): |F^4P| + |M^4P|
};

// Samples of the N_b/rev harmonics: 3 N + N_b + 1 for harmonic content up to N/rev, so that the
// root loads' products of up to three harmonics (content to 3N/rev) do not alias onto N_b/rev. Against
// 240 samples the 4/rev amplitudes of both blades agree to 1e-13 (docs/model.md, "Hub loads").
int hub_load_samples(int max_harmonic, int blades);

// Mean: the trim's Gauss-point sum (PeriodicResponse::hub_mean); N_b/rev harmonics: the root loads
// of the response's projected harmonic content, sampled uniformly.
HubLoads hub_loads(const response::BladeModel& model, const response::PeriodicResponse& r);

// Hub loads summed over the blades at `samples` equally spaced azimuths (an independent path, for
// tests and plots: explicit sum over the blades of the root loads of the response's harmonic
// content). Rows: samples, columns: 6 components.
Eigen::MatrixXd hub_load_history(const response::BladeModel& model, const response::PeriodicResponse& r,
                                 int samples);

// Harmonic coefficients [mean, cos1, sin1, ..., cosN, sinN] of uniformly sampled periodic data.
Eigen::VectorXd harmonics(const Eigen::VectorXd& samples, int max_harmonic);

// Tip deflection harmonics in the rotating frame: rows w, v, φ; [mean, cos1, sin1, ...].
Eigen::MatrixXd tip_response(const response::BladeModel& model, const response::PeriodicResponse& r,
                             int max_harmonic);

}  // namespace rotoropt::hubloads
