// Single-cell thin-walled box spar, Eq. (16-18), in the paper's dimensional units, converted to the
// nondimensional set of docs/model.md §1 with m0 = baseline spar mass per unit length (docs/model.md §2).
#pragma once

#include <cmath>

#include "rotoropt/core/jet.hpp"

namespace rotoropt::section {

inline constexpr double kGravityInPerS2 = 386.08858;  // g, in/s², to turn weight density into mass density

struct BoxBeamConstants {
  double E = 0.0;       // psi
  double G = 0.0;       // psi
  double rho = 0.0;     // mass density, lb·s²/in⁴
  double omega = 0.0;   // rad/s
  double radius = 0.0;  // in
  double m0 = 0.0;      // reference mass per unit length, lb·s²/in²
  // Scales that make the dimensional quantities nondimensional.
  double mass_scale() const { return m0; }
  double bending_scale() const { return m0 * omega * omega * std::pow(radius, 4); }
  double axial_scale() const { return m0 * omega * omega * radius * radius; }
};

// Dimensional box-beam section, Eq. (16a-d), (18). b_s, h_s, t_b, t_h in inches.
template <class T>
struct BoxBeamDimensional {
  T EIy, EIz, GJ, EA, area;
};

template <class T>
BoxBeamDimensional<T> box_beam_dimensional(double E, double G, const T& b, const T& h, const T& tb,
                                           const T& th) {
  BoxBeamDimensional<T> d;
  d.EIy = E * h * h / 6.0 * (3.0 * b * tb + h * th);             // Eq. (16a)
  d.EIz = E * b * b / 6.0 * (b * tb + 3.0 * h * th);             // Eq. (16b)
  d.GJ = G * 2.0 * b * b * h * h * tb * th / (b * th + h * tb);  // Eq. (16c), Bredt, Eq. (17)
  d.area = 2.0 * (b * tb + h * th);                              // Eq. (18)
  d.EA = E * d.area;                                             // Eq. (16d)
  return d;
}

// Nondimensional box-beam section: mass and stiffnesses, and the polar radius of gyration of the
// tension-carrying area, k_A² = (I_y + I_z) / A, from the same wall geometry.
template <class T>
struct BoxBeamStiffness {
  T mass, EIy, EIz, GJ, EA, kA;
};

template <class T>
BoxBeamStiffness<T> box_beam_stiffness(const BoxBeamConstants& k, const T& b, const T& h, const T& tb,
                                       const T& th) {
  const BoxBeamDimensional<T> d = box_beam_dimensional(k.E, k.G, b, h, tb, th);
  BoxBeamStiffness<T> s;
  s.mass = k.rho * d.area / k.mass_scale();
  s.EIy = d.EIy / k.bending_scale();
  s.EIz = d.EIz / k.bending_scale();
  s.GJ = d.GJ / k.bending_scale();
  s.EA = d.EA / k.axial_scale();
  s.kA = sqrt((d.EIy + d.EIz) / d.EA) / k.radius;
  return s;
}

}  // namespace rotoropt::section
