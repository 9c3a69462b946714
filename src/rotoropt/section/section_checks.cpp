// Plausibility of the sections each element ends up with (section_checks.hpp, docs/input.md).
#include "rotoropt/section/section_checks.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "rotoropt/section/design.hpp"

namespace rotoropt::section {

using namespace rotoropt::input;

namespace {

bool within(double v, std::pair<double, double> r) {
  return v >= r.first && v <= r.second;
}

std::string range_text(std::pair<double, double> r) {
  return fmt::format("[{}, {}]", r.first, r.second);
}

// "key" or "key[i]" for per-element data given as an array.
std::string element_key(std::string_view key, std::size_t n, int e) {
  return n > 1 ? fmt::format("{}[{}]", key, e) : std::string(key);
}

// The per-element values of design variable j (0..5) in case `c` ([design] or [blade.boxbeam]).
std::vector<double>& values_of(CaseInput& c, int j) {
  DesignInput& d = c.design;
  if (j < 2 || c.blade.section == SectionKind::generic) {
    std::vector<double>* v[] = {&d.m_ns, &d.y_ns, &d.y0, &d.EIy_scale, &d.EIz_scale, &d.GJ_scale};
    return *v[j];
  }
  BoxBeamInput& b = *c.blade.boxbeam;
  std::vector<double>* v[] = {&b.b_s, &b.h_s, &b.t_b, &b.t_h};
  return *v[j - 2];
}
}  // namespace

std::optional<Implausible> find_implausible_section(const CaseInput& c, double chord) {
  const SectionModel model = make_section_model(c);
  const Eigen::VectorXd D = initial_design(c);
  const auto sections = element_sections<double>(model, D);
  const bool generic = c.blade.section == SectionKind::generic;
  const auto n = static_cast<std::size_t>(c.blade.elements);
  const DesignInput& d = c.design;
  // Uniform design values are written as one number; otherwise name the element.
  const auto uniform = [](const std::vector<double>& v) {
    return std::all_of(v.begin(), v.end(), [&](double x) { return x == v.front(); });
  };
  const auto dkey = [&](std::string_view key, const std::vector<double>& v, int e) {
    return element_key(key, uniform(v) ? 1 : n, e);
  };
  for (int e = 0; e < c.blade.elements; ++e) {
    const SectionProperties<double>& b = model.baseline[e];
    const SectionProperties<double>& s = sections[e];
    // The structural c.g. and its chordwise radius of gyration: km2² = ∫ρη²/m ≥ (∫ρη/m)² = eg².
    const double y0 = generic ? d.y0[e] : 0.0;
    const double eg_s = b.eg + y0 * chord;
    const std::string eg_key = y0 != 0.0 ? dkey("design.y0", d.y0, e) : std::string("blade.properties.eg");
    if (eg_s < -0.75 * chord || eg_s > 0.25 * chord)
      return Implausible{eg_key, fmt::format("element {}: the c.g. offset eg + y0*c = {:.6g} must lie on the "
                                             "chord, in [{}, {}] (elastic axis at the quarter chord)",
                                             e, eg_s, -0.75 * chord, 0.25 * chord)};
    if (!(std::abs(eg_s) < b.km2))
      return Implausible{
          eg_key,
          fmt::format("element {}: the c.g. offset eg + y0*c = {:.6g} must be smaller in size than the "
                      "chordwise radius of gyration km2 = {:.6g} (km2 >= |eg| for any mass "
                      "distribution; equal only for all mass at one point)",
                      e, eg_s, b.km2)};
    const double km = std::hypot(b.km1, b.km2);
    if (km < 0.05 * chord)
      return Implausible{"blade.properties.km2",
                         fmt::format("element {}: the polar radius of gyration sqrt(km1^2 + km2^2) = {:.6g} "
                                     "must be at least 5% of the chord ({:.6g}): a blade section's mass "
                                     "spreads over its chord",
                                     e, km, 0.05 * chord)};
    struct Stiff {
      std::string_view name, key, scale_key;
      double value;
      std::pair<double, double> range;
      const std::vector<double>* scale;
    };
    const std::pair<double, double> bending = bending_range(c.analysis.plausibility);
    const Stiff stiff[] = {
        {"mass m/m0", "blade.properties.mass", "design.m_ns", s.mass, kMassRange, &d.m_ns},
        {"flap stiffness EIy", "blade.properties.EIy", "design.EIy_scale", s.EIy, bending, &d.EIy_scale},
        {"lag stiffness EIz", "blade.properties.EIz", "design.EIz_scale", s.EIz, bending, &d.EIz_scale},
        {"torsional stiffness GJ", "blade.properties.GJ", "design.GJ_scale", s.GJ, bending, &d.GJ_scale},
        {"axial stiffness EA", "blade.properties.EA", "", s.EA, kAxialRange, nullptr}};
    for (const Stiff& k : stiff) {
      if (within(k.value, k.range)) continue;
      if (!generic)
        return Implausible{
            "blade.boxbeam",
            fmt::format("element {}: the box beam gives a nondimensional {} of {:.6g}, outside "
                        "{} (from E, G, weight_density, rpm, radius and the element's b_s, "
                        "h_s, t_b, t_h)",
                        e, k.name, k.value, range_text(k.range))};
      const bool scaled = k.scale != nullptr && (*k.scale)[e] != (k.scale == &d.m_ns ? 0.0 : 1.0);
      return Implausible{scaled ? dkey(k.scale_key, *k.scale, e) : std::string(k.key),
                         fmt::format("element {}: the {} of the design is {:.6g}, outside {}", e, k.name,
                                     k.value, range_text(k.range))};
    }
    if (!generic && s.kA > chord)
      return Implausible{"blade.boxbeam", fmt::format("element {}: the box's radius of gyration kA = {:.6g} "
                                                      "exceeds the chord {} (the spar does not fit)",
                                                      e, s.kA, chord)};
  }
  // The Lock number is defined with I0 = m0 R³/3 (docs/model.md §1): the blade's own flap inertia sets the
  // Lock number it actually has.
  if (c.aero) {
    double Ib = 0.0;
    const double e0 = c.rotor.hub_offset, len = 1.0 - e0;
    for (int e = 0; e < c.blade.elements; ++e) {
      const double r0 = e0 + len * c.blade.element_edges[e], r1 = e0 + len * c.blade.element_edges[e + 1];
      Ib += sections[e].mass * (r1 * r1 * r1 - r0 * r0 * r0) / 3.0;
    }
    const double effective = c.aero->lock_number * (1.0 / 3.0) / Ib;
    if (effective < kLockRange.first || effective > kLockRange.second)
      return Implausible{
          "aero.lock_number",
          fmt::format("the blade's flap inertia is {:.4g} times m0 R^3/3, so its effective Lock number is "
                      "{} x {:.4g} = {:.4g}, outside {} (the blade's mass does not match the m0 of the Lock "
                      "number)",
                      3.0 * Ib, c.aero->lock_number, 1.0 / (3.0 * Ib), effective, range_text(kLockRange))};
  }
  if (!generic) {
    const BoxBeamInput& bx = *c.blade.boxbeam;
    const double c_in = chord * bx.radius_in;
    for (std::size_t e = 0; e < n; ++e) {
      if (bx.b_s[e] > c_in)
        return Implausible{element_key("blade.boxbeam.b_s", uniform(bx.b_s) ? 1 : n, static_cast<int>(e)),
                           fmt::format("must fit in the chord, aero.chord * blade.boxbeam.radius = {:.6g} in "
                                       "(got {})",
                                       c_in, bx.b_s[e])};
      if (bx.h_s[e] > 0.25 * c_in)
        return Implausible{
            element_key("blade.boxbeam.h_s", uniform(bx.h_s) ? 1 : n, static_cast<int>(e)),
            fmt::format("must fit in the airfoil's thickness, at most 25% of the chord = {:.6g} "
                        "in (got {})",
                        0.25 * c_in, bx.h_s[e])};
    }
  }
  return std::nullopt;
}

std::optional<Implausible> find_bad_design_variable(const CaseInput& c) {
  if (auto p = find_bad_design_selection(c)) return p;
  const DesignVariablesInput dv = design_variables_of(c);
  const std::vector<int>& elements = dv.elements;
  const DesignVariableNames& names = design_variable_names(c.blade.section);
  // The sections the bounds allow must be plausible too: the element checks of the initial design
  // (find_implausible_section) at each bound of each free variable (the others at their initial value),
  // and with every free variable at its lower, then at its upper bound (the box's mass and
  // stiffnesses grow with each dimension, so these corners hold their extremes).
  const double chord = c.aero ? c.aero->chord : kDefaultChord;
  const auto section_at = [&](const std::vector<int>& which, bool upper) {
    CaseInput at = c;
    for (int j : which) {
      std::vector<double>& v = values_of(at, j);
      for (int e1 : elements) v[static_cast<std::size_t>(e1 - 1)] = upper ? dv.upper[j] : dv.lower[j];
    }
    return find_implausible_section(at, chord);
  };
  for (int j : dv.variables) {
    for (bool upper : {false, true}) {
      if (auto p = section_at({j}, upper))
        return Implausible{
            fmt::format("design_variables.bounds.{}", names[j]),
            fmt::format("the {} bound {} makes the section implausible: {}: {}", upper ? "upper" : "lower",
                        upper ? dv.upper[j] : dv.lower[j], p->key, p->problem)};
    }
  }
  for (bool upper : {false, true}) {
    if (auto p = section_at(dv.variables, upper))
      return Implausible{
          "design_variables.bounds",
          fmt::format("every free variable at its {} bound makes the section implausible: {}: {}",
                      upper ? "upper" : "lower", p->key, p->problem)};
  }
  return std::nullopt;
}

std::optional<Implausible> find_implausible_sections(const CaseInput& c) {
  const double chord = c.aero ? c.aero->chord : kDefaultChord;
  std::optional<Implausible> p = find_implausible_section(c, chord);
  if (!p && c.design_variables.given) p = find_bad_design_variable(c);
  // The checks see the section analysed, the built blade's: say so when factors made it.
  if (p && c.blade.property_factors.given) p->problem += " (the section with [blade.property_factors])";
  return p;
}

}  // namespace rotoropt::section
