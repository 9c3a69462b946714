// Helpers for tests: cases built in code, independent of the case-file parser.
#pragma once

#include <cmath>
#include <string>

#include "rotoropt/input/case_input.hpp"

namespace rotoropt::test {

// A uniform blade with the given properties, `elements` equal elements, no design additions.
inline input::CaseInput uniform_case(int elements, double mass, double EIy, double EIz, double GJ, double EA,
                                     double km1, double km2, double kA, double eg = 0.0, double eA = 0.0) {
  input::CaseInput c;
  c.path = "<test>";
  c.rotor.blades = 4;
  c.blade.elements = elements;
  for (int e = 0; e <= elements; ++e) c.blade.element_edges.push_back(double(e) / elements);
  auto& p = c.blade.properties;
  p.mass.values = {mass};
  p.EIy.values = {EIy};
  p.EIz.values = {EIz};
  p.GJ.values = {GJ};
  p.EA.values = {EA};
  p.km1.values = {km1};
  p.km2.values = {km2};
  p.kA.values = {kA};
  p.eg.values = {eg};
  p.eA.values = {eA};
  p.twist_deg.values = {0.0};
  auto fill = [&](std::vector<double>& v, double x) { v.assign(elements, x); };
  fill(c.design.m_ns, 0.0);
  fill(c.design.y_ns, 0.0);
  fill(c.design.y0, 0.0);
  fill(c.design.EIy_scale, 1.0);
  fill(c.design.EIz_scale, 1.0);
  fill(c.design.GJ_scale, 1.0);
  return c;
}

// The generic blade of Table 1 with the paper's initial design (1 % m0 at +0.05c), docs/model.md §2, §8.
inline input::CaseInput generic_case(int elements = 5) {
  input::CaseInput c = uniform_case(elements, 1.0, 0.0108, 0.0268, 0.00615, 1.0e4, 0.0132, 0.0247, 0.029);
  c.design.m_ns.assign(elements, 0.01);
  c.design.y_ns.assign(elements, 0.05);
  c.aero = input::AeroInput{};
  return c;
}

inline std::string source_path(const std::string& rel) {
  return std::string(ROTOROPT_SOURCE_DIR) + "/" + rel;
}

}  // namespace rotoropt::test

namespace rotoropt::test {

// The box-beam blade of Table 2 with the initial design (docs/model.md §2, §8) and the torsional
// radii of gyration chosen for 4.25/rev (docs/model.md).
inline input::CaseInput boxbeam_case(int elements = 5) {
  input::CaseInput c = generic_case(elements);
  c.blade.section = input::SectionKind::boxbeam;
  input::BoxBeamInput b;
  b.b_s.assign(elements, 3.0);
  b.h_s.assign(elements, 1.2);
  b.t_b.assign(elements, 0.3);
  b.t_h.assign(elements, 0.3);
  b.youngs_modulus_psi = 10.5e6;
  b.shear_modulus_psi = 2.6e6;
  b.weight_density_lb_in3 = 0.08;
  b.rotor_speed_rpm = 360.0;
  b.radius_in = 193.0;
  c.blade.boxbeam = b;
  c.blade.properties.km1.values = {0.01212};
  c.blade.properties.km2.values = {0.02267};
  c.aero->chord = 10.6 / 193.0;
  return c;
}

// An articulated root with flap and lag springs and a lag damper, hub offset, precone, linear pretwist,
// c.g. and tension-axis offsets, modal damping, Drees inflow and a wind-tunnel trim: the terms that the
// shipped cases leave at zero, on 8 variables spread over the kinds and elements.
// The generic blade on an articulated root: flap and lag springs, a lag damper, hub offset, precone,
// −8° linear pretwist (given per station or uniform, `twist_by_station`), c.g. and tension-axis
// offsets: the terms the shipped cases leave at zero (the sensitivity tests' common blade).
inline input::CaseInput articulated_generic(bool twist_by_station = true) {
  auto c = input::read_case(source_path("cases/generic.toml"));
  c.rotor.root = input::RootType::articulated;
  c.rotor.hub_offset = 0.05;
  c.rotor.flap_spring = 0.05;
  c.rotor.lag_spring = 0.08;
  c.rotor.lag_damper = 0.02;
  c.rotor.precone_deg = 2.5;
  auto& pr = c.blade.properties;
  if (twist_by_station) {
    pr.station = {0.0, 1.0};
    pr.twist_deg.values = {0.0, -8.0};
  } else {
    pr.twist_deg.values = {-8.0};
  }
  pr.eg.values = {0.002};
  pr.eA.values = {0.001};
  return c;
}

// With 2 % modal damping, 8 modes, Drees inflow and a wind-tunnel trim as well.
inline input::CaseInput articulated_case() {
  auto c = articulated_generic();
  c.analysis.structural_damping = 0.02;
  c.analysis.modes = 8;
  c.aero->inflow = input::InflowModel::drees;
  c.trim->type = input::TrimType::wind_tunnel;
  c.trim->CT_over_sigma = 0.07;
  c.trim->shaft_tilt_deg = -3.0;
  return c;
}
}  // namespace rotoropt::test
