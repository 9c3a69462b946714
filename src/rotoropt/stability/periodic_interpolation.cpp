#include "rotoropt/stability/periodic_interpolation.hpp"

#include <cmath>
#include <numbers>

#include "rotoropt/core/contract.hpp"

namespace rotoropt::stability {

double sample_azimuth(int samples, int i) {
  return 2.0 * std::numbers::pi * i / samples;
}

Eigen::VectorXd periodic_interpolation_weights(int samples, double psi) {
  ROTOROPT_DEMAND(samples >= 1);
  Eigen::VectorXd w(samples);
  const bool even = samples % 2 == 0;
  for (int i = 0; i < samples; ++i) {
    const double t = psi - sample_azimuth(samples, i);
    const double s = std::sin(0.5 * t);
    if (std::abs(s) < 1e-14) {  // at the sample itself (t = 0 mod 2π): S_N = 1
      w[i] = 1.0;
      continue;
    }
    const double num = std::sin(0.5 * samples * t);
    w[i] = even ? num * std::cos(0.5 * t) / (samples * s) : num / (samples * s);
  }
  return w;
}

}  // namespace rotoropt::stability
