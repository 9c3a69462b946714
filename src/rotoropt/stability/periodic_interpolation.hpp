// Trigonometric interpolation of a 2π-periodic function from N equispaced samples ψ_i = 2π i / N
// (Trefethen, Spectral Methods in MATLAB, 2000, Ch. 3, the periodic sinc):
//   f(ψ) ≈ Σ_i S_N(ψ − ψ_i) f_i,  S_N(t) = sin(N t / 2) / (N tan(t / 2))  (N even),
//                                  S_N(t) = sin(N t / 2) / (N sin(t / 2))  (N odd),
// exact for trigonometric polynomials of degree below N / 2, and Σ_i S_N(ψ − ψ_i) = 1. The stability
// stage samples the perturbation matrices M, C, K (smooth, periodic, their harmonics falling
// geometrically) and interpolates them to the Magnus points (docs/model.md, "Stability").
#pragma once

#include <Eigen/Core>

namespace rotoropt::stability {

// ψ_i = 2π i / N.
double sample_azimuth(int samples, int i);

// The weights S_N(ψ − ψ_i), i = 0 … N−1 (N ≥ 1, a contract).
Eigen::VectorXd periodic_interpolation_weights(int samples, double psi);

}  // namespace rotoropt::stability
