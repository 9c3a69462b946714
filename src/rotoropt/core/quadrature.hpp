// Gauss–Legendre quadrature on [0, 1].
#pragma once

#include <Eigen/Core>

namespace rotoropt {

struct GaussRule {
  Eigen::VectorXd xi, weight;  // points in [0, 1] and weights summing to 1
};

// n-point rule, exact for polynomials of degree 2n - 1. Rules are computed once and cached.
const GaussRule& gauss_legendre_01(int n);

}  // namespace rotoropt
