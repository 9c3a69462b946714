// Shape functions of the 15-DOF beam element (docs/model.md §2), on ξ ∈ [0, 1] of an element of length l.
//
// Element DOF order (local index):
//   v: 0 v1, 1 v1', 2 v2, 3 v2'        Hermite cubic
//   w: 4 w1, 5 w1', 6 w2, 7 w2'        Hermite cubic
//   φ: 8 φ1, 9 φ_mid, 10 φ2            quadratic Lagrange (ξ = 0, 1/2, 1)
//   u: 11 u1, 12 u_1/3, 13 u_2/3, 14 u2  cubic Lagrange (ξ = 0, 1/3, 2/3, 1)
// Derivatives are with respect to the spanwise coordinate x (not ξ).
#pragma once

#include <Eigen/Core>

namespace rotoropt::structure {

inline constexpr int kElementDofs = 15;
inline constexpr int kV = 0, kW = 4, kPhi = 8, kU = 11;

struct ShapeAt {
  Eigen::Vector4d H, dH, ddH;  // Hermite: value, d/dx, d²/dx² (for v and w)
  Eigen::Vector3d P, dP;       // quadratic Lagrange (φ)
  Eigen::Vector4d L, dL;       // cubic Lagrange (u)
};

inline ShapeAt shape_at(double xi, double l) {
  ShapeAt s;
  const double x = xi, x2 = xi * xi, x3 = x2 * xi;
  s.H << 1 - 3 * x2 + 2 * x3, l * (x - 2 * x2 + x3), 3 * x2 - 2 * x3, l * (-x2 + x3);
  s.dH << (-6 * x + 6 * x2) / l, 1 - 4 * x + 3 * x2, (6 * x - 6 * x2) / l, -2 * x + 3 * x2;
  s.ddH << (-6 + 12 * x) / (l * l), (-4 + 6 * x) / l, (6 - 12 * x) / (l * l), (-2 + 6 * x) / l;
  s.P << (1 - x) * (1 - 2 * x), 4 * x * (1 - x), x * (2 * x - 1);
  s.dP << (4 * x - 3) / l, (4 - 8 * x) / l, (4 * x - 1) / l;
  const double a = 1.0 / 3.0, b = 2.0 / 3.0;
  s.L << -4.5 * (x - a) * (x - b) * (x - 1), 13.5 * x * (x - b) * (x - 1), -13.5 * x * (x - a) * (x - 1),
      4.5 * x * (x - a) * (x - b);
  s.dL << -4.5 * ((x - b) * (x - 1) + (x - a) * (x - 1) + (x - a) * (x - b)),
      13.5 * ((x - b) * (x - 1) + x * (x - 1) + x * (x - b)),
      -13.5 * ((x - a) * (x - 1) + x * (x - 1) + x * (x - a)),
      4.5 * ((x - a) * (x - b) + x * (x - b) + x * (x - a));
  s.dL /= l;
  return s;
}

}  // namespace rotoropt::structure
