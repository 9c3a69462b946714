#include "rotoropt/core/quadrature.hpp"

#include <cmath>
#include <map>
#include <mutex>
#include <numbers>

#include "rotoropt/core/contract.hpp"

namespace rotoropt {

namespace {
GaussRule compute_rule(int n) {
  GaussRule r;
  r.xi.resize(n);
  r.weight.resize(n);
  for (int i = 0; i < n; ++i) {
    // Newton on the Legendre polynomial P_n from the Chebyshev-like initial guess.
    double z = std::cos(std::numbers::pi * (i + 0.75) / (n + 0.5));
    double dp = 1.0;
    for (int it = 0; it < 100; ++it) {
      double p0 = 1.0, p1 = z;
      for (int k = 2; k <= n; ++k) {
        const double p2 = ((2.0 * k - 1.0) * z * p1 - (k - 1.0) * p0) / k;
        p0 = p1;
        p1 = p2;
      }
      if (n == 1) p0 = 1.0, p1 = z;
      dp = n * (z * p1 - p0) / (z * z - 1.0);
      const double dz = p1 / dp;
      z -= dz;
      if (std::abs(dz) < 1e-16) break;
    }
    r.xi[i] = 0.5 * (1.0 - z);
    r.weight[i] = 1.0 / ((1.0 - z * z) * dp * dp);  // (2 / ((1-z²) P'²)) / 2 for [0, 1]
  }
  return r;
}
}  // namespace

const GaussRule& gauss_legendre_01(int n) {
  ROTOROPT_DEMAND_MSG(n >= 1, "a Gauss-Legendre rule of {} points", n);
  static std::mutex mutex;
  static std::map<int, GaussRule> cache;
  std::lock_guard<std::mutex> lock(mutex);
  auto it = cache.find(n);
  if (it == cache.end()) it = cache.emplace(n, compute_rule(n)).first;
  return it->second;
}

}  // namespace rotoropt
