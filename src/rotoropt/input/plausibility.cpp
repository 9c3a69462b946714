// Cross-key plausibility and problem size of a case (docs/input.md, "Plausibility").
#include "rotoropt/input/plausibility.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string_view>
#include <vector>

#include "rotoropt/core/errors.hpp"

namespace rotoropt::input {
namespace {

SectionCheck section_check = nullptr;  // registered by section/design.cpp

constexpr double kMinLagFrequency2 = 1e-3;  // (0.032/rev)²: below this the lag hinge carries no torque

// "key" or "key[i]" for a distribution given as an array.
std::string dist_key(std::string_view key, const Distribution& d, std::size_t i) {
  return d.values.size() > 1 ? fmt::format("{}[{}]", key, i) : std::string(key);
}

// Raw property values against the chord: radii of gyration no larger than the chord, offsets on it.
std::optional<Implausible> check_against_chord(const CaseInput& c, double chord) {
  const BladeProperties& p = c.blade.properties;
  struct Radius {
    std::string_view key;
    const Distribution* d;
  };
  for (const Radius& r : {Radius{"blade.properties.km1", &p.km1}, Radius{"blade.properties.km2", &p.km2},
                          Radius{"blade.properties.kA", &p.kA}}) {
    for (std::size_t i = 0; i < r.d->values.size(); ++i) {
      if (r.d->values[i] <= chord) continue;
      return Implausible{dist_key(r.key, *r.d, i),
                         fmt::format("must not exceed the chord aero.chord = {} (got {}): all of the "
                                     "section lies within the chord, so its radii of gyration do too",
                                     chord, r.d->values[i])};
    }
  }
  for (const Radius& r : {Radius{"blade.properties.eg", &p.eg}, Radius{"blade.properties.eA", &p.eA}}) {
    for (std::size_t i = 0; i < r.d->values.size(); ++i) {
      const double v = r.d->values[i];
      if (v >= -0.75 * chord && v <= 0.25 * chord) continue;
      return Implausible{dist_key(r.key, *r.d, i),
                         fmt::format("must be in [{}, {}] (got {}): a point on the chord, between the "
                                     "trailing edge 0.75c behind and the leading edge 0.25c ahead of the "
                                     "elastic axis at the quarter chord (aero.chord = {})",
                                     -0.75 * chord, 0.25 * chord, v, chord)};
    }
  }
  return std::nullopt;
}

std::optional<Implausible> check_root(const CaseInput& c) {
  const RotorInput& r = c.rotor;
  if (r.root != RootType::articulated) return std::nullopt;
  // Rotating lag frequency of a uniform articulated blade: ν² = (3/2) e/(1 − e) + K_ζ / I_b, I_b = 1/3.
  const double nu2 = 1.5 * r.hub_offset / (1.0 - r.hub_offset) + 3.0 * r.lag_spring;
  if (nu2 >= kMinLagFrequency2) return std::nullopt;
  return Implausible{
      "rotor.hub_offset",
      fmt::format(
          "with root = \"articulated\", hub_offset = {} and lag_spring = {} leave the lag hinge without "
          "stiffness: the blade cannot carry torque (lag frequency about {:.3g}/rev); give a "
          "hub_offset of at least 0.001 or a lag_spring of at least 0.00034",
          r.hub_offset, r.lag_spring, std::sqrt(nu2))};
}

std::optional<Implausible> check_solidity(const CaseInput& c) {
  if (!c.aero) return std::nullopt;
  const double sigma = c.rotor.blades * c.aero->chord / M_PI;
  if (std::abs(c.aero->solidity - sigma) <= 0.2 * sigma) return std::nullopt;
  return Implausible{"aero.solidity",
                     fmt::format("must agree within 20% with blades * chord / pi = {:.5g} (got {}): solidity "
                                 "is the blade area over the disk area",
                                 sigma, c.aero->solidity)};
}

std::optional<Implausible> check_size(const CaseInput& c, double memory_budget) {
  const ProblemSize z = estimate_size(c);
  const AnalysisInput& a = c.analysis;
  const int sm = std::min(a.stability_modes, a.modes);
  if (z.seconds() > a.max_run_seconds) {
    // Name the keys of the stage that costs most.
    std::string key = "blade.elements", with = "";
    if (z.response_seconds >= z.modes_seconds && z.response_seconds >= z.stability_seconds) {
      key = "analysis.modes";
      with =
          fmt::format(" with analysis.time_elements = {}, analysis.time_order = {}: {:.0f} response unknowns",
                      a.time_elements, a.time_order, z.response_unknowns);
    } else if (z.stability_seconds >= z.modes_seconds) {
      const double E = c.blade.elements;
      key = 6.5e-5 * a.floquet_samples * E >= 4e-8 * a.floquet_steps * sm * sm * sm
                ? "analysis.floquet_samples"
                : "analysis.floquet_steps";
      with = fmt::format(" with analysis.stability_modes = {} (used: {}) and blade.elements = {}",
                         a.stability_modes, sm, c.blade.elements);
    }
    return Implausible{
        key, fmt::format("too large a problem{}: estimated run time {:.3g} s (modes {:.2g} s, "
                         "response {:.2g} s, stability {:.2g} s), more than the {} s allowed by "
                         "analysis.max_run_seconds; use fewer elements, modes, time elements or "
                         "Magnus steps, or raise it",
                         with, z.seconds(), z.modes_seconds, z.response_seconds, z.stability_seconds,
                         a.max_run_seconds)};
  }
  if (z.memory_bytes > memory_budget)
    return Implausible{"analysis.modes",
                       fmt::format("with analysis.time_elements, analysis.time_order, blade.elements: the "
                                   "analysis would need about {:.3g} GB, more than the {:.3g} GB this "
                                   "machine allows (half its memory, at most 16 GiB)",
                                   z.memory_bytes / 1e9, memory_budget / 1e9)};
  return std::nullopt;
}

}  // namespace

std::optional<Implausible> find_bad_design_selection(const CaseInput& c) {
  const DesignVariablesInput dv = design_variables_of(c);
  const int n = c.blade.elements;
  if (dv.elements_given && dv.mesh_elements != n)
    return Implausible{
        "design_variables.elements",
        fmt::format("selects elements of the case's {}-element mesh, but the blade now has {} "
                    "elements (--elements re-meshes it): state the selection for the new mesh, "
                    "or leave the key out to free every element",
                    dv.mesh_elements, n)};
  const std::vector<int>& elements = dv.elements;
  const bool generic = c.blade.section == SectionKind::generic;
  const DesignVariableNames& names = design_variable_names(c.blade.section);
  const DesignInput& d = c.design;
  // The initial value of variable j on every element, and the key it comes from.
  const auto initial = [&](int j) -> std::pair<const std::vector<double>*, std::string> {
    if (j == 0) return {&d.m_ns, "design.m_ns"};
    if (j == 1) return {&d.y_ns, "design.y_ns"};
    if (generic) {
      const std::vector<double>* v[] = {&d.y0, &d.EIy_scale, &d.EIz_scale, &d.GJ_scale};
      return {v[j - 2], fmt::format("design.{}", names[j])};
    }
    const BoxBeamInput& b = *c.blade.boxbeam;
    const std::vector<double>* v[] = {&b.b_s, &b.h_s, &b.t_b, &b.t_h};
    return {v[j - 2], fmt::format("blade.boxbeam.{}", names[j])};
  };
  const auto is_free = [&](int j) {
    return std::find(dv.variables.begin(), dv.variables.end(), j) != dv.variables.end();
  };
  for (int j : dv.variables) {
    const auto [values, key] = initial(j);
    const double first = values->front();  // (clang 14 captures no structured binding)
    const bool uniform =
        std::all_of(values->begin(), values->end(), [first](double x) { return x == first; });
    for (int e1 : elements) {
      const double v = (*values)[static_cast<std::size_t>(e1 - 1)];
      if (v >= dv.lower[j] && v <= dv.upper[j]) continue;
      return Implausible{
          uniform ? key : fmt::format("{}[{}]", key, e1 - 1),
          fmt::format("initial value {} of free variable {}[{}] is outside its bounds [{}, {}] "
                      "(design_variables.bounds.{})",
                      v, names[j], e1, dv.lower[j], dv.upper[j], names[j])};
    }
  }
  if (!generic) {
    // Every wall the bounds allow must leave a hollow: 2 t < side for the thickest wall and the
    // smallest side within the bounds (a fixed dimension keeps its initial value).
    struct Wall {
      int wall, side;
    };
    for (const Wall w : {Wall{4, 3}, Wall{5, 2}}) {
      if (!is_free(w.wall) && !is_free(w.side)) continue;  // both fixed: [blade.boxbeam] checked them
      const auto [walls, wall_key] = initial(w.wall);
      const auto [sides, side_key] = initial(w.side);
      for (int e1 : elements) {
        const auto i = static_cast<std::size_t>(e1 - 1);
        const double t_max = is_free(w.wall) ? dv.upper[w.wall] : (*walls)[i];
        const double s_min = is_free(w.side) ? dv.lower[w.side] : (*sides)[i];
        if (2.0 * t_max < s_min) continue;
        const std::string_view bound_of = is_free(w.wall) ? names[w.wall] : names[w.side];
        return Implausible{
            fmt::format("design_variables.bounds.{}", bound_of),
            fmt::format("the bounds allow walls that leave no hollow on element {}: 2*{} = {} >= {} = {} "
                        "({} {}, {} {}); need 2*{} < {}",
                        e1, names[w.wall], 2.0 * t_max, names[w.side], s_min,
                        is_free(w.wall) ? "upper bound of" : "fixed", names[w.wall],
                        is_free(w.side) ? "lower bound of" : "fixed", names[w.side], names[w.wall],
                        names[w.side])};
      }
    }
  }
  return std::nullopt;
}

std::pair<double, double> bending_range(Plausibility p) {
  return p == Plausibility::idealized ? std::pair{kBendingRange.first, kIdealizedMax} : kBendingRange;
}
std::pair<double, double> hinge_spring_range(Plausibility p) {
  return p == Plausibility::idealized ? std::pair{kHingeSpringRange.first, kIdealizedMax} : kHingeSpringRange;
}
std::pair<double, double> lag_damper_range(Plausibility p) {
  return p == Plausibility::idealized ? std::pair{kLagDamperRange.first, kIdealizedMax} : kLagDamperRange;
}

std::optional<std::string> plausibility_notice(const CaseInput& c) {
  if (c.analysis.plausibility != Plausibility::idealized) return std::nullopt;
  static_assert(kIdealizedMax == 1e3, "the notice names the widened bound");
  return "plausibility: idealized (stiffness and hinge ranges widened to 1e3; docs/input.md)";
}

void register_section_check(SectionCheck check) {
  section_check = check;
}

ProblemSize estimate_size(const CaseInput& c) {
  const AnalysisInput& a = c.analysis;
  ProblemSize z;
  constexpr double kTrimUnknowns = 7;
  z.response_unknowns = double(a.modes) * a.time_elements * a.time_order + kTrimUnknowns;
  // Per element: v, v', w, w' at a new node, two more axial and one more torsion node (15 per element).
  z.structure_dofs = 9.0 * c.blade.elements + 6.0;
  const double sm = std::min(a.stability_modes, a.modes);
  const double n = z.response_unknowns, d = z.structure_dofs, s2 = 2.0 * sm, E = c.blade.elements;
  // Measured: the modes eigenproblems (solved twice by analyze) grow as dofs³; the response as the
  // dense factorisations (N³) plus the residual assembly over the elements (E·N); the stability as
  // the samples, each evaluating the perturbation matrices over the elements, and the Magnus steps, each
  // exponentiating a (2·modes)² matrix.
  z.modes_seconds = 3e-9 * d * d * d;
  z.response_seconds = 1.2e-10 * n * n * n + 2.7e-5 * E * n;
  z.stability_seconds = 6.5e-5 * a.floquet_samples * E + 4e-8 * a.floquet_steps * sm * sm * sm;
  // The coupled tangent and its copies (Jacobian, LU), the modes eigenproblem (K, M, shapes, parents,
  // workspace), the Floquet state and transition matrices.
  z.memory_bytes = 8.0 * (3.0 * n * n + 10.0 * d * d + 20.0 * s2 * s2);
  return z;
}

double memory_budget_bytes() {
  constexpr double kCap = 16.0 * 1024 * 1024 * 1024;
  const long pages = ::sysconf(_SC_PHYS_PAGES), page = ::sysconf(_SC_PAGE_SIZE);
  if (pages <= 0 || page <= 0) return kCap / 4;  // unknown machine: assume 8 GiB
  return std::min(kCap, 0.5 * double(pages) * double(page));
}

std::optional<Implausible> find_implausible(const CaseInput& c, double memory_budget) {
  const double chord = c.aero ? c.aero->chord : kDefaultChord;
  if (auto p = check_size(c, memory_budget)) return p;
  if (auto p = check_root(c)) return p;
  if (auto p = check_solidity(c)) return p;
  if (auto p = check_against_chord(c, chord)) return p;
  // The sections of the elements, and (with [design_variables]) the designs the bounds allow.
  if (section_check == nullptr)
    throw std::logic_error(
        "input::find_implausible: no section check registered (section/section_checks.hpp is not linked)");
  return section_check(c);
}

std::optional<Implausible> find_implausible(const CaseInput& c) {
  return find_implausible(c, memory_budget_bytes());
}

void check_plausible(const CaseInput& c) {
  if (auto p = find_implausible(c)) throw InputError(fmt::format("{}: {}: {}", c.path, p->key, p->problem));
}

}  // namespace rotoropt::input
