// The centrifugal tension as evaluate_blade forms it (modal_residual.cpp), for the sensitivity stage's
// derivatives of it with respect to the section masses: T(x) = T_outer[e] + m_e ∫_x^{x_e+1}, with
// T_outer[e] = Σ_{l>e} m_l ∫ over element l.
#pragma once

#include <cmath>
#include <vector>

#include "rotoropt/response/modal_residual.hpp"

namespace rotoropt::sensitivity {

// ∫ (e + ξ cβ) cβ dξ over [a, b]: the tension carried across [a, b] per unit mass.
inline double tension_per_mass(const structure::RotorGeometry& rotor, double a, double b) {
  const double cb = std::cos(rotor.precone);
  return cb * (rotor.hub_offset * (b - a) + 0.5 * cb * (b * b - a * a));
}

// T_outer[e]: the tension at the outer end of each element.
inline std::vector<double> outer_tension(const response::BladeModel& model) {
  const int ne = static_cast<int>(model.sections.size());
  const std::vector<double>& xe = model.element_ends;
  std::vector<double> T(ne, 0.0);
  for (int k = ne - 2; k >= 0; --k)
    T[k] = T[k + 1] + model.sections[k + 1].mass * tension_per_mass(model.rotor, xe[k + 1], xe[k + 2]);
  return T;
}

}  // namespace rotoropt::sensitivity
