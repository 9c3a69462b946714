// Case input: the case schema of [rotor], [blade], [design] and [design_variables], and the case file
// as a whole (docs/input.md). The tables are read with the generic TOML reader (toml_reader.hpp),
// whose errors are one line "<file>:<line>: <dotted.key>: <problem>", thrown as rotoropt::InputError;
// [aero], [flight], [trim], [analysis] and [optimization] are in case_schema_analysis.cpp.
#include "rotoropt/input/case_input.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "rotoropt/core/errors.hpp"
#include "rotoropt/input/case_schema.hpp"
#include "rotoropt/input/plausibility.hpp"

namespace rotoropt::input {
namespace {

using namespace schema;

constexpr int kMaxElements = kMaxBladeElements;
constexpr double kMaxChord = kChordRange.second;

constexpr EnumName<RootType> kRootNames[] = {{"hingeless", RootType::hingeless},
                                             {"articulated", RootType::articulated}};
constexpr EnumName<SectionKind> kSectionNames[] = {{"generic", SectionKind::generic},
                                                   {"boxbeam", SectionKind::boxbeam}};

RotorInput read_rotor(const TableView& t, Plausibility plausibility) {
  check_unknown_keys(
      t, {"blades", "hub_offset", "precone_deg", "root", "flap_spring", "lag_spring", "lag_damper"});
  RotorInput r;
  // Plausibility ranges: docs/input.md gives the reason for each.
  r.blades = require_int(t, "blades", {2, 12});
  r.hub_offset = get_number(t, "hub_offset", closed(0.0, 0.25), r.hub_offset);
  r.precone_deg = get_number(t, "precone_deg", closed(-10.0, 10.0), r.precone_deg);
  r.root = require_string_enum(t, "root", kRootNames);
  const auto [spring_lo, spring_hi] = hinge_spring_range(plausibility);
  const auto [damper_lo, damper_hi] = lag_damper_range(plausibility);
  const RealKey<RotorInput> kHinge[] = {
      {"flap_spring", closed(spring_lo, spring_hi), &RotorInput::flap_spring},
      {"lag_spring", closed(spring_lo, spring_hi), &RotorInput::lag_spring},
      {"lag_damper", closed(damper_lo, damper_hi), &RotorInput::lag_damper}};
  read_optional(t, r, kHinge);
  if (r.root == RootType::hingeless) {
    for (const auto& k : kHinge) {
      if (r.*k.field != 0.0)
        t.fail(t.find(k.key), t.path(k.key),
               fmt::format("only allowed with root = \"articulated\" (got {})", r.*k.field));
    }
  }
  return r;
}

enum class Need { required, optional, forbidden };

struct PropertyKey {
  std::string_view key;
  Range range;
  Need generic;  // with section = "generic"
  Need boxbeam;  // with section = "boxbeam"
  double fallback;
  Distribution BladeProperties::*field;
};

constexpr PropertyKey kProperties[] = {
    {"mass", closed(kMassRange.first, kMassRange.second), Need::required, Need::forbidden, 0.0,
     &BladeProperties::mass},
    {"EIy", closed(kBendingRange.first, kBendingRange.second), Need::required, Need::forbidden, 0.0,
     &BladeProperties::EIy},
    {"EIz", closed(kBendingRange.first, kBendingRange.second), Need::required, Need::forbidden, 0.0,
     &BladeProperties::EIz},
    {"GJ", closed(kBendingRange.first, kBendingRange.second), Need::required, Need::forbidden, 0.0,
     &BladeProperties::GJ},
    {"EA", closed(kAxialRange.first, kAxialRange.second), Need::required, Need::forbidden, 0.0,
     &BladeProperties::EA},
    // Radii of gyration and offsets are checked against the chord once [aero] is read (plausibility.cpp).
    {"km1", closed(0.0, kMaxChord), Need::required, Need::required, 0.0, &BladeProperties::km1},
    {"km2", open_closed(0.0, kMaxChord), Need::required, Need::required, 0.0, &BladeProperties::km2},
    {"kA", closed(0.0, kMaxChord), Need::optional, Need::forbidden, 0.0, &BladeProperties::kA},
    {"eg", kAny, Need::optional, Need::optional, 0.0, &BladeProperties::eg},
    {"eA", kAny, Need::optional, Need::optional, 0.0, &BladeProperties::eA},
    {"twist_deg", closed(-45.0, 45.0), Need::optional, Need::optional, 0.0, &BladeProperties::twist_deg},
};

// The range of property `p`: bending and torsion stiffnesses follow the plausibility setting.
Range property_range(const PropertyKey& p, Plausibility plausibility) {
  if (p.field != &BladeProperties::EIy && p.field != &BladeProperties::EIz && p.field != &BladeProperties::GJ)
    return p.range;
  const auto [lo, hi] = bending_range(plausibility);
  return closed(lo, hi);
}

BladeProperties read_properties(const TableView& t, SectionKind section, Plausibility plausibility) {
  std::vector<std::string_view> known{"station"};
  for (const auto& p : kProperties) known.push_back(p.key);
  check_unknown_keys(t, known);

  const toml::node* first_array = nullptr;
  std::string_view first_array_key;
  for (const auto& p : kProperties) {
    const toml::node* node = t.find(p.key);
    if (node == nullptr) continue;
    if ((section == SectionKind::generic ? p.generic : p.boxbeam) == Need::forbidden)
      t.fail(node, t.path(p.key), "not allowed with section = \"boxbeam\" (it follows from [blade.boxbeam])");
    if (node->is_array() && first_array == nullptr) {
      first_array = node;
      first_array_key = p.key;
    }
  }

  BladeProperties out;
  if (t.find("station") != nullptr) out.station = read_grid(t, "station");
  if (first_array != nullptr && out.station.empty())
    t.missing("station", fmt::format("{} is an array", t.path(first_array_key)));

  for (const auto& p : kProperties) {
    const Need need = section == SectionKind::generic ? p.generic : p.boxbeam;
    if (need == Need::forbidden) continue;  // left empty: the structural code derives it
    auto d = get_at_stations(t, p.key, property_range(p, plausibility), out.station.size());
    if (!d && need == Need::required) t.missing(p.key);
    out.*p.field = Distribution{d ? std::move(*d) : std::vector<double>{p.fallback}};
  }
  if (first_array == nullptr) out.station.clear();  // all uniform: stations play no part
  return out;
}

// Ranges of the box-beam dimensions, in (shared by [blade.boxbeam] and [design_variables.bounds]).
constexpr Range kBoxSideRange = closed(0.1, 100.0);
constexpr Range kBoxWallRange = closed(0.001, 10.0);

BoxBeamInput read_boxbeam(const TableView& t, int elements) {
  check_unknown_keys(t, {"b_s", "h_s", "t_b", "t_h", "E", "G", "weight_density", "rpm", "radius",
                         "baseline_b_s", "baseline_h_s", "baseline_t_b", "baseline_t_h"});
  BoxBeamInput bb;
  const Numbers b_s = require_per_element(t, "b_s", kBoxSideRange, elements);
  const Numbers h_s = require_per_element(t, "h_s", kBoxSideRange, elements);
  const Numbers t_b = require_per_element(t, "t_b", kBoxWallRange, elements);
  const Numbers t_h = require_per_element(t, "t_h", kBoxWallRange, elements);
  // Each wall pair must leave a hollow: 2 t_b < h_s and 2 t_h < b_s.
  const auto check_wall = [&](const Numbers& wall, const Numbers& side, std::string_view wall_name,
                              std::string_view side_name) {
    for (std::size_t i = 0; i < wall.values.size(); ++i) {
      if (2.0 * wall.values[i] < side.values[i]) continue;
      const std::string at = wall.is_array || side.is_array ? fmt::format(" at element {}", i) : "";
      t.fail(wall.nodes[i], wall.key_at(i),
             fmt::format("must satisfy 2*{} < {} (got {} = {}, {} = {}{})", wall_name, side_name, wall_name,
                         wall.values[i], side_name, side.values[i], at));
    }
  };
  check_wall(t_b, h_s, "t_b", "h_s");
  check_wall(t_h, b_s, "t_h", "b_s");
  bb.b_s = b_s.values;
  bb.h_s = h_s.values;
  bb.t_b = t_b.values;
  bb.t_h = t_h.values;
  // The baseline spar (m0, I_b): all four or none.
  const std::optional<Numbers> base[4] = {get_per_element(t, "baseline_b_s", kBoxSideRange, elements),
                                          get_per_element(t, "baseline_h_s", kBoxSideRange, elements),
                                          get_per_element(t, "baseline_t_b", kBoxWallRange, elements),
                                          get_per_element(t, "baseline_t_h", kBoxWallRange, elements)};
  const int given =
      static_cast<int>(base[0].has_value()) + base[1].has_value() + base[2].has_value() + base[3].has_value();
  if (given != 0 && given != 4) {
    const char* names[4] = {"baseline_b_s", "baseline_h_s", "baseline_t_b", "baseline_t_h"};
    for (int k = 0; k < 4; ++k)
      if (!base[k]) t.missing(names[k], "the baseline spar is given by all four baseline_ keys or none");
  }
  if (given == 4) {
    bb.baseline_b_s = base[0]->values, bb.baseline_h_s = base[1]->values;
    bb.baseline_t_b = base[2]->values, bb.baseline_t_h = base[3]->values;
  }
  bb.youngs_modulus_psi = require_number(t, "E", closed(1e5, 1e8));
  bb.shear_modulus_psi = require_number(t, "G", closed(1e4, 1e8));
  if (bb.shear_modulus_psi > bb.youngs_modulus_psi)
    t.fail(t.find("G"), t.path("G"),
           fmt::format("must not exceed E (got G = {}, E = {}; G = E/(2(1+nu)) < E for any solid)",
                       bb.shear_modulus_psi, bb.youngs_modulus_psi));
  bb.weight_density_lb_in3 = require_number(t, "weight_density", closed(0.005, 1.0));
  bb.rotor_speed_rpm = require_number(t, "rpm", closed(10.0, 20000.0));
  bb.radius_in = require_number(t, "radius", closed(5.0, 2000.0));
  return bb;
}

// [blade.property_factors]: the built blade's properties over the design's (docs/input.md). Absent: all
// ones. The box dimensions' factors only with a box beam, and the factored walls must leave a hollow.
PropertyFactors read_property_factors(const std::optional<TableView>& t, const BladeInput& b) {
  PropertyFactors f;
  struct Key {
    std::string_view key;
    bool box_only;
    std::vector<double> PropertyFactors::*field;
  };
  static constexpr Key kKeys[] = {
      {"mass", false, &PropertyFactors::mass}, {"EIy", false, &PropertyFactors::EIy},
      {"EIz", false, &PropertyFactors::EIz},   {"GJ", false, &PropertyFactors::GJ},
      {"b_s", true, &PropertyFactors::b_s},    {"h_s", true, &PropertyFactors::h_s},
      {"t_b", true, &PropertyFactors::t_b},    {"t_h", true, &PropertyFactors::t_h}};
  std::optional<Numbers> given[std::size(kKeys)];
  if (t) {
    std::vector<std::string_view> known;
    for (const Key& k : kKeys) known.push_back(k.key);
    check_unknown_keys(*t, known);
    f.given = true;
  }
  const Range range = closed(kPropertyFactorRange.first, kPropertyFactorRange.second);
  for (std::size_t i = 0; i < std::size(kKeys); ++i) {
    const Key& k = kKeys[i];
    if (t && k.box_only && b.section != SectionKind::boxbeam && t->find(k.key) != nullptr)
      t->fail(t->find(k.key), t->path(k.key),
              "only allowed with section = \"boxbeam\" (it multiplies a box dimension; the section is "
              "\"generic\")");
    given[i] = t ? get_per_element(*t, k.key, range, b.elements) : std::nullopt;
    f.*k.field = given[i] ? given[i]->values : std::vector<double>(static_cast<std::size_t>(b.elements), 1.0);
  }
  if (!t || b.section != SectionKind::boxbeam) return f;
  // Each wall pair of the built box must leave a hollow, as the design's must: 2 t_b < h_s, 2 t_h < b_s.
  const BoxBeamInput& bx = *b.boxbeam;
  const auto check_wall = [&](std::size_t wall, std::size_t side, const std::vector<double>& w,
                              const std::vector<double>& s) {
    const std::vector<double>& fw = f.*kKeys[wall].field;
    const std::vector<double>& fs = f.*kKeys[side].field;
    for (std::size_t e = 0; e < w.size(); ++e) {
      if (2.0 * w[e] * fw[e] < s[e] * fs[e]) continue;
      const std::size_t key = given[wall] ? wall : side;
      t->fail(
          given[key]->nodes[e], given[key]->key_at(e),
          fmt::format("the built box has no hollow at element {}: 2*{}*{} = {} must be below {}*{} = {}", e,
                      kKeys[wall].key, fw[e], 2.0 * w[e] * fw[e], kKeys[side].key, fs[e], s[e] * fs[e]));
    }
  };
  if (given[6] || given[5]) check_wall(6, 5, bx.t_b, bx.h_s);  // t_b, h_s
  if (given[7] || given[4]) check_wall(7, 4, bx.t_h, bx.b_s);  // t_h, b_s
  return f;
}

BladeInput read_blade(const TableView& t, Plausibility plausibility) {
  check_unknown_keys(t,
                     {"elements", "element_edges", "section", "properties", "boxbeam", "property_factors"});
  BladeInput b;
  b.section = get_string_enum(t, "section", kSectionNames).value_or(SectionKind::generic);

  const std::optional<int> elements = find_int(t, "elements", {1, kMaxElements});
  if (t.find("element_edges") != nullptr) {
    b.element_edges = read_grid(t, "element_edges");
    const auto n = static_cast<std::int64_t>(b.element_edges.size()) - 1;
    if (n > kMaxElements)
      t.fail(t.find("element_edges"), t.path("element_edges"),
             fmt::format("must define 1 to {} elements (got {})", kMaxElements, n));
    if (elements && *elements != n)
      t.fail(t.find("elements"), t.path("elements"),
             fmt::format("disagrees with {} ({} here, {} elements there)", t.path("element_edges"), *elements,
                         n));
    b.elements = static_cast<int>(n);
  } else if (elements) {
    b.elements = *elements;
    for (int i = 0; i <= b.elements; ++i) b.element_edges.push_back(static_cast<double>(i) / b.elements);
  } else {
    t.missing("elements", fmt::format("give it or {}", t.path("element_edges")));
  }

  const std::optional<TableView> box = find_table(t, "boxbeam");
  if (box && b.section != SectionKind::boxbeam)
    t.fail(box->table, box->name, "only allowed with section = \"boxbeam\" (the section is \"generic\")");

  b.properties = read_properties(require_table(t, "properties"), b.section, plausibility);
  if (b.section == SectionKind::boxbeam)
    b.boxbeam = read_boxbeam(box ? *box : require_table(t, "boxbeam", "section = \"boxbeam\""), b.elements);
  b.property_factors = read_property_factors(find_table(t, "property_factors"), b);
  return b;
}

struct DesignKey {
  std::string_view key;
  Range range;
  double fallback;
  bool generic_only;  // with section = "boxbeam" it must keep the default
  std::vector<double> DesignInput::*field;
};

constexpr DesignKey kDesign[] = {
    {"m_ns", closed(0.0, 5.0), 0.0, false, &DesignInput::m_ns},
    // Points on the chord, whose elastic axis is at the quarter chord (docs/model.md §1).
    {"y_ns", closed(-0.75, 0.25), 0.0, false, &DesignInput::y_ns},
    {"y0", closed(-0.75, 0.25), 0.0, true, &DesignInput::y0},
    {"EIy_scale", closed(0.05, 20.0), 1.0, true, &DesignInput::EIy_scale},
    {"EIz_scale", closed(0.05, 20.0), 1.0, true, &DesignInput::EIz_scale},
    {"GJ_scale", closed(0.05, 20.0), 1.0, true, &DesignInput::GJ_scale},
};

// `t` is absent when the case has no [design] table: every key takes its default.
DesignInput read_design(const std::optional<TableView>& t, const BladeInput& blade) {
  if (t) {
    std::vector<std::string_view> known;
    for (const auto& d : kDesign) known.push_back(d.key);
    check_unknown_keys(*t, known);
  }
  DesignInput out;
  for (const auto& d : kDesign) {
    std::optional<Numbers> v = t ? get_per_element(*t, d.key, d.range, blade.elements) : std::nullopt;
    if (!v) {
      out.*d.field = std::vector<double>(static_cast<std::size_t>(blade.elements), d.fallback);
      continue;
    }
    if (d.generic_only && blade.section == SectionKind::boxbeam) {
      for (std::size_t i = 0; i < v->values.size(); ++i) {
        if (v->values[i] != d.fallback)
          t->fail(v->nodes[i], v->key_at(i),
                  fmt::format("only allowed with section = \"generic\"; must be {} for \"boxbeam\" (got {})",
                              d.fallback, v->values[i]));
      }
    }
    out.*d.field = std::move(v->values);
  }
  return out;
}

// The schema range of each of the six design variables of a section kind, for their bounds: the same
// as the range of the initial value ([design], [blade.boxbeam]).
Range design_variable_range(SectionKind kind, int j) {
  if (j < 2 || kind == SectionKind::generic) return kDesign[j].range;
  return j < 4 ? kBoxSideRange : kBoxWallRange;
}

std::string list_names(const DesignVariableNames& names) {
  std::string out;
  for (const char* n : names) out += fmt::format("{}{}", out.empty() ? "" : ", ", n);
  return out;
}

std::string_view kind_name(SectionKind kind) {
  return kind == SectionKind::generic ? "generic" : "boxbeam";
}

// The index (0..5) of design variable `name` for a blade of section `kind`, or a failure that says
// whether it belongs to the other section kind or to none.
int design_variable_index(const TableView& t, const toml::node* at, const std::string& key, SectionKind kind,
                          std::string_view name) {
  const DesignVariableNames& mine = design_variable_names(kind);
  for (int j = 0; j < kDesignPerElement; ++j)
    if (name == mine[j]) return j;
  const SectionKind other = kind == SectionKind::generic ? SectionKind::boxbeam : SectionKind::generic;
  const DesignVariableNames& theirs = design_variable_names(other);
  const bool is_other = std::find(theirs.begin(), theirs.end(), name) != theirs.end();
  const std::string problem =
      is_other ? fmt::format("design variable \"{}\" is only for section = \"{}\"", name, kind_name(other))
               : fmt::format("\"{}\" is not a design variable", name);
  t.fail(at, key, fmt::format("{} (section = \"{}\" has {})", problem, kind_name(kind), list_names(mine)));
}

// [design_variables]; `t` is absent when the case has none: every variable is free, default bounds.
DesignVariablesInput read_design_variables(const std::optional<TableView>& t, const BladeInput& blade) {
  DesignVariablesInput dv;
  dv.given = t.has_value();
  dv.mesh_elements = blade.elements;
  dv.lower = default_lower_bounds(blade.section);
  dv.upper = default_upper_bounds(blade.section);
  for (int j = 0; j < kDesignPerElement; ++j) dv.variables.push_back(j);
  if (!t) return dv;
  check_unknown_keys(*t, {"names", "elements", "bounds"});

  // An array with at least one entry (each entry checked by the caller).
  const auto nonempty_array = [&](std::string_view key, std::string_view what,
                                  std::string_view one) -> const toml::array* {
    const toml::node* node = t->find(key);
    if (node == nullptr) return nullptr;
    const auto* arr = node->as_array();
    if (arr == nullptr)
      t->fail(node, t->path(key), fmt::format("expected an array of {}, got {}", what, type_name(*node)));
    if (arr->empty()) t->fail(node, t->path(key), fmt::format("must list at least one {}", one));
    return arr;
  };

  if (const toml::array* names = nonempty_array("names", "variable names", "variable")) {
    dv.variables.clear();
    std::vector<std::size_t> first(kDesignPerElement, 0);
    for (std::size_t i = 0; i < names->size(); ++i) {
      const toml::node& n = (*names)[i];
      const std::string key = fmt::format("{}[{}]", t->path("names"), i);
      const auto* s = n.as_string();
      if (s == nullptr) t->fail(&n, key, fmt::format("expected a string, got {}", type_name(n)));
      const int j = design_variable_index(*t, &n, key, blade.section, s->get());
      if (std::find(dv.variables.begin(), dv.variables.end(), j) != dv.variables.end())
        t->fail(&n, key, fmt::format("\"{}\" is named twice (also at names[{}])", s->get(), first[j]));
      first[j] = i;
      dv.variables.push_back(j);
    }
    std::sort(dv.variables.begin(), dv.variables.end());
  }

  if (const toml::array* elements = nonempty_array("elements", "element numbers", "element")) {
    dv.elements_given = true;
    std::vector<std::size_t> first(static_cast<std::size_t>(blade.elements) + 1, 0);
    for (std::size_t i = 0; i < elements->size(); ++i) {
      const toml::node& n = (*elements)[i];
      const std::string key = fmt::format("{}[{}]", t->path("elements"), i);
      const auto* v = n.as_integer();
      if (v == nullptr) t->fail(&n, key, fmt::format("expected an integer, got {}", type_name(n)));
      if (v->get() < 1 || v->get() > blade.elements)
        t->fail(
            &n, key,
            fmt::format("element {} does not exist: the blade has {} elements, counted from 1 at the root",
                        v->get(), blade.elements));
      const int e = static_cast<int>(v->get());
      if (std::find(dv.elements.begin(), dv.elements.end(), e) != dv.elements.end())
        t->fail(&n, key, fmt::format("element {} is listed twice (also at elements[{}])", e, first[e]));
      first[e] = i;
      dv.elements.push_back(e);
    }
    std::sort(dv.elements.begin(), dv.elements.end());
  }

  if (const std::optional<TableView> b = find_table(*t, "bounds")) {
    for (auto&& [k, node] : *b->table) {
      const std::string key = b->path(k.str());
      const int j = design_variable_index(*b, &node, key, blade.section, k.str());
      const Numbers pair = read_numbers(*b, node, key, design_variable_range(blade.section, j), false);
      if (pair.values.size() != 2)
        b->fail(&node, key, fmt::format("expected [lower, upper], 2 numbers (got {})", pair.values.size()));
      if (!(pair.values[0] < pair.values[1]))
        b->fail(
            &node, key,
            fmt::format("lower bound {} must be below the upper bound {}", pair.values[0], pair.values[1]));
      dv.lower[j] = pair.values[0];
      dv.upper[j] = pair.values[1];
    }
  }
  return dv;
}

}  // namespace

const DesignVariableNames& design_variable_names(SectionKind kind) {
  static constexpr DesignVariableNames kGeneric = {"m_ns",      "y_ns",      "y0",
                                                   "EIy_scale", "EIz_scale", "GJ_scale"};
  static constexpr DesignVariableNames kBox = {"m_ns", "y_ns", "b_s", "h_s", "t_b", "t_h"};
  return kind == SectionKind::generic ? kGeneric : kBox;
}

// docs/model.md §8. The box beam's t_b upper bound is 0.49 in, not the paper's 0.50: with h_s down to
// 1.00 in, t_b = 0.50 would leave no hollow (2 t_b = h_s), which [blade.boxbeam] refuses.
const std::array<double, kDesignPerElement>& default_lower_bounds(SectionKind kind) {
  static constexpr std::array<double, kDesignPerElement> kGeneric = {0.0, -0.20, -0.10, 0.5, 0.5, 0.5};
  static constexpr std::array<double, kDesignPerElement> kBox = {0.0, -0.20, 2.50, 1.00, 0.20, 0.20};
  return kind == SectionKind::generic ? kGeneric : kBox;
}
const std::array<double, kDesignPerElement>& default_upper_bounds(SectionKind kind) {
  static constexpr std::array<double, kDesignPerElement> kGeneric = {0.25, 0.20, 0.10, 1.5, 1.5, 1.5};
  static constexpr std::array<double, kDesignPerElement> kBox = {0.25, 0.20, 3.50, 1.27, 0.49, 0.50};
  return kind == SectionKind::generic ? kGeneric : kBox;
}

DesignVariablesInput design_variables_of(const CaseInput& c) {
  DesignVariablesInput dv = c.design_variables;
  if (!dv.given) {
    dv = DesignVariablesInput{};
    dv.mesh_elements = c.blade.elements;
    dv.lower = default_lower_bounds(c.blade.section);
    dv.upper = default_upper_bounds(c.blade.section);
    for (int j = 0; j < kDesignPerElement; ++j) dv.variables.push_back(j);
  }
  if (!dv.elements_given) {
    dv.elements.clear();
    for (int e = 1; e <= c.blade.elements; ++e) dv.elements.push_back(e);
  }
  return dv;
}

std::vector<int> free_elements(const CaseInput& c) {
  return design_variables_of(c).elements;
}

CaseInput parse_case(const std::string& toml_text, const std::string& name) {
  const toml::table root = parse_document(toml_text, name);
  const TableView top{name, &root, ""};
  check_unknown_keys(top, {"rotor", "blade", "design", "design_variables", "aero", "flight", "trim",
                           "flight_conditions", "analysis", "optimization"});
  // analysis.plausibility sets the ranges of the tables before it, so it is read first (a wrong
  // [analysis] table itself is reported in its turn, below).
  const toml::node* analysis = top.find("analysis");
  const Plausibility plausibility =
      analysis != nullptr && analysis->is_table()
          ? read_plausibility(TableView{top.file, analysis->as_table(), "analysis"})
                .value_or(Plausibility::real)
          : Plausibility::real;
  CaseInput c;
  c.path = name;
  c.rotor = read_rotor(require_table(top, "rotor"), plausibility);
  c.blade = read_blade(require_table(top, "blade"), plausibility);
  c.design = read_design(find_table(top, "design"), c.blade);
  c.design_variables = read_design_variables(find_table(top, "design_variables"), c.blade);
  if (auto t = find_table(top, "aero")) c.aero = read_aero(*t);
  // With [[flight_conditions]], [flight] and [trim] are read under each condition (and may be
  // incomplete on their own); `flight` and `trim` then hold the first condition's.
  c.conditions = read_flight_conditions(top);
  if (c.conditions.empty()) {
    if (auto t = find_table(top, "flight")) c.flight = read_flight(*t);
    if (auto t = find_table(top, "trim")) c.trim = read_trim(*t);
  } else {
    c.flight = c.conditions.front().flight;
    c.trim = c.conditions.front().trim;
  }
  if (auto t = find_table(top, "analysis")) c.analysis = read_analysis(*t);
  // Dynamic inflow couples the blades: their stability is the rotor's, in multiblade coordinates
  // (docs/model.md §7), the default with it; "blade" is refused.
  if (c.aero && c.aero->inflow == InflowModel::pitt_peters) {
    if (c.analysis.stability_coordinates == StabilityCoordinates::blade)
      if (auto t = find_table(top, "analysis"); t && t->find("stability_coordinates"))
        t->fail(t->find("stability_coordinates"), t->path("stability_coordinates"),
                "must be \"multiblade\" with aero.inflow = \"pitt-peters\" (the inflow states couple the "
                "blades)");
    c.analysis.stability_coordinates = StabilityCoordinates::multiblade;
  }
  if (auto t = find_table(top, "optimization")) c.optimization = read_optimization(*t);
  check_condition_names(c);
  if (auto p = find_implausible(c)) top.fail(locate(root, p->key), p->key, p->problem);
  return c;
}

CaseInput read_case(const std::string& path) {
  constexpr std::uintmax_t kMaxCaseFileBytes = 100u << 20;
  return parse_case(read_text_file(path, kMaxCaseFileBytes), path);
}

}  // namespace rotoropt::input
