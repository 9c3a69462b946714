#include "rotoropt/section/design.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "rotoropt/input/plausibility.hpp"
#include "rotoropt/section/distribution.hpp"
#include "rotoropt/section/section_checks.hpp"

namespace rotoropt::section {

namespace {

// The checks of input::find_implausible that need section models (section_checks.hpp), registered
// with the input stage before main, from the file that every program building sections links.
[[maybe_unused]] const bool kSectionChecksRegistered = [] {
  input::register_section_check(&find_implausible_sections);
  return true;
}();

SectionProperties<double> element_mean_properties(const input::BladeInput& blade, int e) {
  const auto& p = blade.properties;
  const double a = blade.element_edges[e], b = blade.element_edges[e + 1];
  auto mean = [&](const input::Distribution& d) { return mean_over(d, p.station, a, b); };
  SectionProperties<double> s{};
  if (blade.section == input::SectionKind::generic) {
    s.mass = mean(p.mass);
    s.EIy = mean(p.EIy);
    s.EIz = mean(p.EIz);
    s.GJ = mean(p.GJ);
    s.EA = mean(p.EA);
    s.kA = mean(p.kA);
  }
  s.km1 = mean(p.km1);
  s.km2 = mean(p.km2);
  s.eg = mean(p.eg);
  s.eA = mean(p.eA);
  return s;
}

}  // namespace

SectionModel make_section_model(const input::CaseInput& c) {
  SectionModel m;
  m.kind = c.blade.section;
  m.elements = c.blade.elements;
  if (c.aero) m.chord = c.aero->chord;
  for (int e = 0; e < m.elements; ++e) m.baseline.push_back(element_mean_properties(c.blade, e));
  if (m.kind == input::SectionKind::boxbeam) {
    const input::BoxBeamInput& bx = *c.blade.boxbeam;
    m.box.E = bx.youngs_modulus_psi;
    m.box.G = bx.shear_modulus_psi;
    m.box.rho = bx.weight_density_lb_in3 / kGravityInPerS2;
    m.box.omega = bx.rotor_speed_rpm * 2.0 * std::numbers::pi / 60.0;
    m.box.radius = bx.radius_in;
    // m0: the baseline spar mass per unit length, averaged over the span (docs/model.md §2).
    // The baseline spar is b_s, h_s, t_b, t_h unless the case names another (an optimum's file).
    const bool own = bx.baseline_b_s.empty();
    const auto& b_s = own ? bx.b_s : bx.baseline_b_s;
    const auto& h_s = own ? bx.h_s : bx.baseline_h_s;
    const auto& t_b = own ? bx.t_b : bx.baseline_t_b;
    const auto& t_h = own ? bx.t_h : bx.baseline_t_h;
    double m0 = 0.0;
    for (int e = 0; e < m.elements; ++e) {
      const double len = c.blade.element_edges[e + 1] - c.blade.element_edges[e];
      m0 += len * m.box.rho * 2.0 * (b_s[e] * t_b[e] + h_s[e] * t_h[e]);
    }
    m.box.m0 = m0;
  }
  // The factors of the built blade; m0 above (the unit of mass per length) stays the design's.
  const input::PropertyFactors& f = c.blade.property_factors;
  if (f.given) {
    const auto at = [](const std::vector<double>& v, int e) {
      return v.empty() ? 1.0 : v[static_cast<std::size_t>(e)];
    };
    for (int e = 0; e < m.elements; ++e)
      m.factors.push_back({at(f.mass, e), at(f.EIy, e), at(f.EIz, e), at(f.GJ, e), at(f.b_s, e), at(f.h_s, e),
                           at(f.t_b, e), at(f.t_h, e)});
  }
  return m;
}

SectionModel as_designed(SectionModel model) {
  model.factors.clear();
  return model;
}

Eigen::VectorXd initial_design(const input::CaseInput& c) {
  const int n = c.blade.elements;
  Eigen::VectorXd D(kDesignPerElement * n);
  const input::DesignInput& d = c.design;
  for (int e = 0; e < n; ++e) {
    const int k = kDesignPerElement * e;
    D[k + 0] = d.m_ns[e];
    D[k + 1] = d.y_ns[e];
    if (c.blade.section == input::SectionKind::generic) {
      D[k + 2] = d.y0[e];
      D[k + 3] = d.EIy_scale[e];
      D[k + 4] = d.EIz_scale[e];
      D[k + 5] = d.GJ_scale[e];
    } else {
      const input::BoxBeamInput& bx = *c.blade.boxbeam;
      D[k + 2] = bx.b_s[e];
      D[k + 3] = bx.h_s[e];
      D[k + 4] = bx.t_b[e];
      D[k + 5] = bx.t_h[e];
    }
  }
  return D;
}

Eigen::VectorXd baseline_design(const input::CaseInput& c) {
  Eigen::VectorXd D = initial_design(c);
  if (c.blade.section == input::SectionKind::boxbeam && !c.blade.boxbeam->baseline_b_s.empty()) {
    const input::BoxBeamInput& bx = *c.blade.boxbeam;
    for (int e = 0; e < c.blade.elements; ++e) {
      const int k = kDesignPerElement * e;
      D[k + 2] = bx.baseline_b_s[e], D[k + 3] = bx.baseline_h_s[e];
      D[k + 4] = bx.baseline_t_b[e], D[k + 5] = bx.baseline_t_h[e];
    }
  }
  for (int e = 0; e < c.blade.elements; ++e) {
    D[kDesignPerElement * e + 0] = 0.0;  // no added non-structural mass
    D[kDesignPerElement * e + 1] = 0.0;
  }
  return D;
}

std::vector<std::string> design_names(const SectionModel& model) {
  const input::DesignVariableNames& names = input::design_variable_names(model.kind);
  std::vector<std::string> out;
  for (int e = 0; e < model.elements; ++e)
    for (int j = 0; j < kDesignPerElement; ++j) out.push_back(fmt::format("{}[{}]", names[j], e + 1));
  return out;
}

}  // namespace rotoropt::section
