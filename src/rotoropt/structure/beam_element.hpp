// Element integrator of the 15-DOF Hodges–Dowell beam element (docs/model.md §2): the linear structural
// mass and stiffness of Eq. (5) about the undeformed blade, in the rotating frame.
//
// Energy densities (per unit length, x along the blade, r = e + x cos β_p the radius, θ the pretwist):
//   U_bend  = ½ (EIz c² + EIy s²) v''² + (EIz − EIy) s c v'' w'' + ½ (EIy c² + EIz s²) w''²
//   U_axial = ½ EA u'² − EA e_A u' (v'' c + w'' s) + EA k_A² θ' u' φ'
//   U_tors  = ½ (GJ + T k_A²) φ'²                                       (tension–torsion)
//   U_geom  = ½ T (v'² + w'²) + T e_A (s v'' − c w'') φ                (centrifugal prestress T(x))
//   V_cf    = −½ m (R_x² + R_y²) of the c.g. plus the lamina's propeller moment, second order:
//             at β_p = 0: −½ m [u² + v²] + m e_g s v φ + m e_g r (c w' − s v') φ + m e_g u (c v' + s w')
//             + ½ m (k_m2² − k_m1²) cos 2θ φ² − ½ m e_g² (c v' + s w')²; with precone see the code.
//             (The tension T(x) omits the O(β_p e_g θ) shift of the c.g. radius.)
//   T_kin   = ½ m (u̇² + v̇² + ẇ²) + ½ m k_m² φ̇² + m e_g (c ẇ − s v̇) φ̇ − m e_g u̇ (c v̇' + s ẇ')
//             + ½ m e_g² (c v̇' + s ẇ')²     (the c.g. of a point mass at e_g, exact to second order)
// with c = cos θ, s = sin θ, T(x) = ∫_x^L m (e + ξ cβ) cβ dξ, k_m² = k_m1² + k_m2².
#pragma once

#include <Eigen/Core>
#include <cmath>

#include "rotoropt/core/jet.hpp"
#include "rotoropt/core/quadrature.hpp"
#include "rotoropt/section/section_properties.hpp"
#include "rotoropt/structure/shape_functions.hpp"

namespace rotoropt::structure {

struct ElementGeometry {
  double x0 = 0.0, x1 = 0.0;          // along-blade coordinates of the element ends, from the blade root, /R
  double twist0 = 0.0, twist1 = 0.0;  // structural pretwist at the ends, rad (linear in between)
  double length() const { return x1 - x0; }
};

struct RotorGeometry {
  double hub_offset = 0.0;  // e/R
  double precone = 0.0;     // β_p, rad
};

template <class T>
using ElementMatrix = Eigen::Matrix<T, kElementDofs, kElementDofs>;

template <class T>
struct ElementMatrices {
  ElementMatrix<T> K, M;
};

// Centrifugal tension carried across an element: T(x0) − T(x1).
template <class T>
T element_tension_increment(const ElementGeometry& g, const RotorGeometry& rotor, const T& mass) {
  const double cb = std::cos(rotor.precone);
  return mass * cb * (rotor.hub_offset * g.length() + 0.5 * cb * (g.x1 * g.x1 - g.x0 * g.x0));
}

namespace detail {
// K += c (x yᵀ + y xᵀ); for x == y pass half of the coefficient of x² in ½ qᵀKq, i.e. c for ½ c x².
template <class T, class V>
inline void add_sym(ElementMatrix<T>& K, const T& c, const V& x, const V& y) {
  for (int i = 0; i < kElementDofs; ++i) {
    if (x[i] == 0.0 && y[i] == 0.0) continue;
    for (int j = 0; j < kElementDofs; ++j) K(i, j) += c * (x[i] * y[j] + y[i] * x[j]);
  }
}
// K += c x xᵀ (the stiffness of an energy density ½ c x²).
template <class T, class V>
inline void add_square(ElementMatrix<T>& K, const T& c, const V& x) {
  for (int i = 0; i < kElementDofs; ++i) {
    if (x[i] == 0.0) continue;
    for (int j = 0; j < kElementDofs; ++j) K(i, j) += c * (x[i] * x[j]);
  }
}
}  // namespace detail

// Field interpolation rows at ξ: each maps the 15 element DOFs to one field quantity.
struct FieldRows {
  using Row = Eigen::Matrix<double, kElementDofs, 1>;
  Row v, dv, ddv, w, dw, ddw, phi, dphi, u, du;
};

inline FieldRows field_rows(double xi, double l) {
  const ShapeAt s = shape_at(xi, l);
  FieldRows f;
  for (auto* r : {&f.v, &f.dv, &f.ddv, &f.w, &f.dw, &f.ddw, &f.phi, &f.dphi, &f.u, &f.du}) r->setZero();
  f.v.segment<4>(kV) = s.H;
  f.dv.segment<4>(kV) = s.dH;
  f.ddv.segment<4>(kV) = s.ddH;
  f.w.segment<4>(kW) = s.H;
  f.dw.segment<4>(kW) = s.dH;
  f.ddw.segment<4>(kW) = s.ddH;
  f.phi.segment<3>(kPhi) = s.P;
  f.dphi.segment<3>(kPhi) = s.dP;
  f.u.segment<4>(kU) = s.L;
  f.du.segment<4>(kU) = s.dL;
  return f;
}

// Linear structural stiffness and mass of one element, Eq. (5). `tension_outboard` is the
// centrifugal tension at the element's outer end (from the elements outboard of it).
template <class T>
ElementMatrices<T> beam_element_matrices(const ElementGeometry& g, const RotorGeometry& rotor,
                                         const section::SectionProperties<T>& s, const T& tension_outboard,
                                         int gauss_points = 6) {
  using detail::add_square;
  using detail::add_sym;
  ElementMatrices<T> out;
  out.K.setZero();
  out.M.setZero();
  const double l = g.length();
  const double cb = std::cos(rotor.precone), sb = std::sin(rotor.precone);
  const double twist_rate = (g.twist1 - g.twist0) / l;
  const T km_sq = s.km1 * s.km1 + s.km2 * s.km2;
  const T EAkA2 = s.EA * s.kA * s.kA;
  const GaussRule& rule = gauss_legendre_01(gauss_points);
  for (int q = 0; q < rule.xi.size(); ++q) {
    const double xi = rule.xi[q];
    const double wq = rule.weight[q] * l;
    const double x = g.x0 + xi * l;
    const double r = rotor.hub_offset + x * cb;
    const double th = g.twist0 + xi * (g.twist1 - g.twist0);
    const double c = std::cos(th), sn = std::sin(th);
    const FieldRows f = field_rows(xi, l);
    // T(x) = T(x1) + m cβ [e (x1 − x) + cβ (x1² − x²)/2]
    const T tension =
        tension_outboard + s.mass * cb * (rotor.hub_offset * (g.x1 - x) + 0.5 * cb * (g.x1 * g.x1 - x * x));
    ElementMatrix<T>& K = out.K;
    ElementMatrix<T>& M = out.M;
    const T W(wq);
    // Bending with pretwisted principal axes.
    add_square(K, W * (s.EIz * (c * c) + s.EIy * (sn * sn)), f.ddv);
    add_square(K, W * (s.EIy * (c * c) + s.EIz * (sn * sn)), f.ddw);
    add_sym(K, W * ((s.EIz - s.EIy) * (sn * c)), f.ddv, f.ddw);
    // Axial, tension-axis offset, pretwist tension–torsion coupling.
    add_square(K, W * s.EA, f.du);
    add_sym(K, W * (-s.EA * s.eA * c), f.du, f.ddv);
    add_sym(K, W * (-s.EA * s.eA * sn), f.du, f.ddw);
    add_sym(K, W * (EAkA2 * twist_rate), f.du, f.dphi);
    // Torsion with tension–torsion.
    add_square(K, W * (s.GJ + tension * s.kA * s.kA), f.dphi);
    // Centrifugal prestress.
    add_square(K, W * tension, f.dv);
    add_square(K, W * tension, f.dw);
    add_sym(K, W * (tension * s.eA * sn), f.ddv, f.phi);
    add_sym(K, W * (-tension * s.eA * c), f.ddw, f.phi);
    // Centrifugal potential −½ m (R_x² + R_y²) of the c.g. (point mass m at e_g on the pitched chord,
    // in the preconed blade) plus the lamina of radii k_m1, (k_m2² − e_g²)^½ about it, expanded to
    // second order: R_x = A + ℓ·q + ..., ℓ = cβ u − sβ w − e_g [cβ (c v' + s w') + sβ c φ],
    // R_y = e_g c + v − e_g s φ − ½ e_g c φ², A = r − sβ e_g s.
    const FieldRows::Row a_row = cb * f.u - sb * f.w;
    const FieldRows::Row b_row = cb * (c * f.dv + sn * f.dw) + (sb * c) * f.phi;
    const T egsq = s.eg * s.eg;
    add_square(K, W * (-s.mass), a_row);
    add_sym(K, W * (s.mass * s.eg), a_row, b_row);
    add_square(K, W * (-s.mass * egsq), b_row);
    add_square(K, W * (-s.mass), f.v);
    add_sym(K, W * (s.mass * s.eg * sn), f.v, f.phi);
    add_square(K, W * (-s.mass * egsq * (sn * sn)), f.phi);
    const T A = r - sb * sn * s.eg;
    add_sym(K, W * (s.mass * s.eg * A * (cb * c)), f.dw, f.phi);
    add_sym(K, W * (-s.mass * s.eg * A * (cb * sn)), f.dv, f.phi);
    add_square(K, W * (s.mass * (egsq * (c * c) - A * s.eg * (sb * sn))), f.phi);
    add_square(K, W * (s.mass * (s.km2 * s.km2 - egsq - s.km1 * s.km1) * (cb * cb * std::cos(2.0 * th))),
               f.phi);
    const FieldRows::Row slope_c = c * f.dv + sn * f.dw;  // for the kinetic energy of the c.g.
    // Kinetic energy.
    add_square(M, W * s.mass, f.u);
    add_square(M, W * s.mass, f.v);
    add_square(M, W * s.mass, f.w);
    add_square(M, W * (s.mass * km_sq), f.phi);
    add_sym(M, W * (-s.mass * s.eg * sn), f.v, f.phi);
    add_sym(M, W * (s.mass * s.eg * c), f.w, f.phi);
    add_sym(M, W * (-s.mass * s.eg * c), f.u, f.dv);
    add_sym(M, W * (-s.mass * s.eg * sn), f.u, f.dw);
    add_square(M, W * (s.mass * s.eg * s.eg), slope_c);
  }
  return out;
}

}  // namespace rotoropt::structure
