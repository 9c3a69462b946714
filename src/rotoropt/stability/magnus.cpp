#include "rotoropt/stability/magnus.hpp"

#include <fmt/format.h>

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <unsupported/Eigen/MatrixFunctions>

#include "rotoropt/core/angles.hpp"
#include "rotoropt/core/contract.hpp"
#include "rotoropt/core/errors.hpp"

namespace rotoropt::stability {

namespace {
constexpr double kTwoPi = 2.0 * std::numbers::pi;
const double kMagnusCommutator = std::sqrt(3.0) / 12.0;
}  // namespace

std::array<double, 2> magnus_gauss_points() {
  return {0.5 - std::sqrt(3.0) / 6.0, 0.5 + std::sqrt(3.0) / 6.0};
}

Eigen::MatrixXd magnus_exponent(const Eigen::MatrixXd& A1, const Eigen::MatrixXd& A2, double h) {
  return 0.5 * h * (A1 + A2) + kMagnusCommutator * h * h * (A2 * A1 - A1 * A2);
}

MagnusPropagation magnus_propagate(const std::function<Eigen::MatrixXd(double)>& state_matrix, int steps) {
  ROTOROPT_DEMAND(steps >= 1);
  MagnusPropagation prop;
  prop.h = kTwoPi / steps;
  prop.steps.reserve(steps);
  const auto c = magnus_gauss_points();
  for (int j = 0; j < steps; ++j) {
    MagnusStep s;
    s.A1 = state_matrix((j + c[0]) * prop.h);
    s.A2 = state_matrix((j + c[1]) * prop.h);
    s.Omega = magnus_exponent(s.A1, s.A2, prop.h);
    if (!s.Omega.allFinite())  // a singular M(ψ) or a non-finite base state
      throw ConvergenceError(
          fmt::format("Floquet stability: non-finite state matrix A(psi) at psi = {:.1f} deg",
                      (j + 0.5) * prop.h * kDegreesPerRadian));
    s.E = s.Omega.exp();
    if (j == 0)
      prop.transition = s.E;
    else
      prop.transition = s.E * prop.transition;
    if (!prop.transition.allFinite())
      throw ConvergenceError(
          fmt::format("Floquet stability: non-finite transition matrix (overflow at psi = {:.1f} deg)",
                      (j + 1) * prop.h * kDegreesPerRadian));
    prop.steps.push_back(std::move(s));
  }
  return prop;
}

}  // namespace rotoropt::stability
