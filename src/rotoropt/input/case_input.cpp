// Case input: the TOML case file, parsed and validated into plain data. Every key is documented in
// docs/input.md. Each error is one line "<file>:<line>: <dotted.key>: <problem>" (":<line>" omitted
// when toml++ does not know it), thrown as rotoropt::InputError.
#include "rotoropt/input/case_input.hpp"

#include <fmt/format.h>
#include <toml++/toml.h>

#include <algorithm>
#include <cerrno>
#include <climits>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

#include "rotoropt/core/errors.hpp"
#include "rotoropt/input/plausibility.hpp"

namespace rotoropt::input {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr int kMaxElements = kMaxBladeElements;
constexpr double kMaxChord = kChordRange.second;

// ---------------------------------------------------------------------------------------------
// Messages

std::string one_line(std::string s) {
  std::replace_if(
      s.begin(), s.end(), [](char c) { return c == '\n' || c == '\r'; }, ' ');
  return s;
}

std::string_view type_name(const toml::node& node) {
  switch (node.type()) {
    case toml::node_type::table:
      return "a table";
    case toml::node_type::array:
      return "an array";
    case toml::node_type::string:
      return "a string";
    case toml::node_type::integer:
      return "an integer";
    case toml::node_type::floating_point:
      return "a float";
    case toml::node_type::boolean:
      return "a boolean";
    case toml::node_type::date:
      return "a date";
    case toml::node_type::time:
      return "a time";
    case toml::node_type::date_time:
      return "a date-time";
    case toml::node_type::none:
      break;
  }
  return "nothing";
}

// A read-only view of one TOML table with its dotted name ("" for the document root).
struct TableView {
  std::string_view file;
  const toml::table* table = nullptr;
  std::string name;

  const toml::node* find(std::string_view key) const { return table->get(key); }
  std::string path(std::string_view key) const {
    return name.empty() ? std::string(key) : fmt::format("{}.{}", name, key);
  }
  // The node whose line locates a problem with the table as a whole (none for the root).
  const toml::node* where() const { return name.empty() ? nullptr : table; }

  [[noreturn]] void fail(const toml::node* at, std::string_view dotted_key, std::string_view problem) const {
    const auto line = at != nullptr ? at->source().begin.line : 0u;
    std::string msg = line > 0 ? fmt::format("{}:{}: ", file, line) : fmt::format("{}: ", file);
    // A key is named in full unless it is absurdly long (a hostile file): then its start is enough.
    constexpr std::size_t kMaxKeyShown = 100;
    if (dotted_key.size() > kMaxKeyShown)
      msg += fmt::format("{}... ({} characters): ", dotted_key.substr(0, kMaxKeyShown), dotted_key.size());
    else if (!dotted_key.empty())
      msg += fmt::format("{}: ", dotted_key);
    msg += problem;
    throw InputError(one_line(std::move(msg)));
  }
  [[noreturn]] void missing(std::string_view key, std::string_view why = {}) const {
    fail(where(), path(key),
         why.empty() ? "missing required key" : fmt::format("missing required key ({})", why));
  }
};

// ---------------------------------------------------------------------------------------------
// Value ranges

// An interval of allowed real values; an infinite bound is no bound.
struct Range {
  double lo = -kInf;
  double hi = kInf;
  bool lo_closed = false;
  bool hi_closed = false;

  bool contains(double v) const { return (lo_closed ? v >= lo : v > lo) && (hi_closed ? v <= hi : v < hi); }
  std::string describe() const {
    if (std::isinf(hi)) {
      if (lo == 0.0 && !lo_closed) return "must be positive";
      return fmt::format("must be {} {}", lo_closed ? ">=" : ">", lo);
    }
    if (std::isinf(lo)) return fmt::format("must be {} {}", hi_closed ? "<=" : "<", hi);
    return fmt::format("must be in {}{}, {}{}", lo_closed ? '[' : '(', lo, hi, hi_closed ? ']' : ')');
  }
};

constexpr Range kAny{};
// A closed interval [lo, hi]; (lo, hi] with `lo_open`.
constexpr Range closed(double lo, double hi) {
  return {lo, hi, true, true};
}
constexpr Range open_closed(double lo, double hi) {
  return {lo, hi, false, true};
}

// A closed interval of allowed integers.
struct IntRange {
  std::int64_t lo = 1;
  std::int64_t hi = INT_MAX;

  std::string describe(std::int64_t v) const {
    if (hi == INT_MAX && v < lo) return fmt::format("must be >= {}", lo);
    return fmt::format("must be between {} and {}", lo, hi);
  }
};

// ---------------------------------------------------------------------------------------------
// Helpers: one key of one table

// The number in `node` (TOML integer or float), finite and within `range`.
double as_number(const TableView& t, const toml::node& node, std::string_view key, Range range) {
  double v = 0.0;
  if (const auto* i = node.as_integer()) {
    v = static_cast<double>(i->get());
  } else if (const auto* f = node.as_floating_point()) {
    v = f->get();
  } else {
    t.fail(&node, key, fmt::format("expected a number, got {}", type_name(node)));
  }
  if (!std::isfinite(v)) t.fail(&node, key, fmt::format("must be finite (got {})", v));
  if (!range.contains(v)) t.fail(&node, key, fmt::format("{} (got {})", range.describe(), v));
  return v;
}

std::optional<double> find_number(const TableView& t, std::string_view key, Range range) {
  const toml::node* node = t.find(key);
  if (node == nullptr) return std::nullopt;
  return as_number(t, *node, t.path(key), range);
}

// An optional number with its default.
double get_number(const TableView& t, std::string_view key, Range range, double fallback) {
  return find_number(t, key, range).value_or(fallback);
}

double require_number(const TableView& t, std::string_view key, Range range) {
  if (auto v = find_number(t, key, range)) return *v;
  t.missing(key);
}

std::optional<int> find_int(const TableView& t, std::string_view key, IntRange range) {
  const toml::node* node = t.find(key);
  if (node == nullptr) return std::nullopt;
  const auto* i = node->as_integer();
  if (i == nullptr) t.fail(node, t.path(key), fmt::format("expected an integer, got {}", type_name(*node)));
  const std::int64_t v = i->get();
  if (v < range.lo || v > range.hi)
    t.fail(node, t.path(key), fmt::format("{} (got {})", range.describe(v), v));
  return static_cast<int>(v);
}

int get_int(const TableView& t, std::string_view key, IntRange range, int fallback) {
  return find_int(t, key, range).value_or(fallback);
}

int require_int(const TableView& t, std::string_view key, IntRange range) {
  if (auto v = find_int(t, key, range)) return *v;
  t.missing(key);
}

template <class E>
struct EnumName {
  std::string_view name;
  E value;
};

template <class E, std::size_t N>
std::optional<E> get_string_enum(const TableView& t, std::string_view key, const EnumName<E> (&names)[N]) {
  const toml::node* node = t.find(key);
  if (node == nullptr) return std::nullopt;
  const auto* s = node->as_string();
  if (s == nullptr) t.fail(node, t.path(key), fmt::format("expected a string, got {}", type_name(*node)));
  std::string choices;
  for (const auto& n : names) {
    if (n.name == s->get()) return n.value;
    choices += fmt::format("{}\"{}\"", choices.empty() ? "" : ", ", n.name);
  }
  t.fail(node, t.path(key), fmt::format("must be one of {} (got \"{}\")", choices, s->get()));
}

template <class E, std::size_t N>
E require_string_enum(const TableView& t, std::string_view key, const EnumName<E> (&names)[N]) {
  if (auto v = get_string_enum(t, key, names)) return *v;
  t.missing(key);
}

// A number or an array of numbers, with the node of each value (for messages).
struct Numbers {
  std::string key;  // dotted
  std::vector<double> values;
  std::vector<const toml::node*> nodes;
  bool is_array = false;

  std::string key_at(std::size_t i) const { return is_array ? fmt::format("{}[{}]", key, i) : key; }
};

Numbers read_numbers(const TableView& t, const toml::node& node, std::string key, Range range,
                     bool allow_scalar) {
  Numbers out{std::move(key), {}, {}, node.is_array()};
  if (const auto* arr = node.as_array()) {
    for (std::size_t i = 0; i < arr->size(); ++i) {
      const toml::node& e = (*arr)[i];
      out.values.push_back(as_number(t, e, out.key_at(i), range));
      out.nodes.push_back(&e);
    }
  } else if (allow_scalar && node.is_number()) {
    out.values.push_back(as_number(t, node, out.key, range));
    out.nodes.push_back(&node);
  } else {
    t.fail(&node, out.key,
           fmt::format("expected {}an array of numbers, got {}", allow_scalar ? "a number or " : "",
                       type_name(node)));
  }
  return out;
}

// A strictly increasing array of numbers from exactly 0 to exactly 1 (station, element_edges).
std::vector<double> read_grid(const TableView& t, std::string_view key) {
  const Numbers g = read_numbers(t, *t.find(key), t.path(key), kAny, false);
  const auto& v = g.values;
  const auto where = [&](std::size_t i) { return i < g.nodes.size() ? g.nodes[i] : t.find(key); };
  if (v.size() < 2) t.fail(where(0), g.key, fmt::format("must have at least 2 values (got {})", v.size()));
  if (v.front() != 0.0) t.fail(where(0), g.key_at(0), fmt::format("must be 0 (got {})", v.front()));
  for (std::size_t i = 1; i < v.size(); ++i) {
    if (!(v[i] > v[i - 1]))
      t.fail(where(i), g.key_at(i),
             fmt::format("must be strictly increasing (got {} after {})", v[i], v[i - 1]));
  }
  if (v.back() != 1.0)
    t.fail(where(v.size() - 1), g.key_at(v.size() - 1), fmt::format("must be 1 (got {})", v.back()));
  return v;
}

// A number (uniform) or an array of values at the `n_station` stations.
std::optional<Distribution> get_distribution(const TableView& t, std::string_view key, Range range,
                                             std::size_t n_station) {
  const toml::node* node = t.find(key);
  if (node == nullptr) return std::nullopt;
  Numbers d = read_numbers(t, *node, t.path(key), range, true);
  if (d.is_array && d.values.size() != n_station)
    t.fail(node, d.key,
           fmt::format("expected {} values (one per station), got {}", n_station, d.values.size()));
  return Distribution{std::move(d.values)};
}

// A number (every element) or an array of one value per element; broadcast to `elements` values.
std::optional<Numbers> get_per_element(const TableView& t, std::string_view key, Range range, int elements) {
  const toml::node* node = t.find(key);
  if (node == nullptr) return std::nullopt;
  Numbers p = read_numbers(t, *node, t.path(key), range, true);
  const auto n = static_cast<std::size_t>(elements);
  if (p.is_array && p.values.size() != n)
    t.fail(node, p.key, fmt::format("expected {} values (one per element), got {}", n, p.values.size()));
  if (!p.is_array) {
    p.values.assign(n, p.values.front());
    p.nodes.assign(n, p.nodes.front());
  }
  return p;
}

Numbers require_per_element(const TableView& t, std::string_view key, Range range, int elements) {
  if (auto p = get_per_element(t, key, range, elements)) return std::move(*p);
  t.missing(key);
}

void check_unknown_keys(const TableView& t, const std::vector<std::string_view>& known) {
  for (auto&& [k, node] : *t.table) {
    if (std::find(known.begin(), known.end(), k.str()) != known.end()) continue;
    std::string list;
    for (auto name : known) list += fmt::format("{}{}", list.empty() ? "" : ", ", name);
    t.fail(&node, t.path(k.str()),
           fmt::format("unknown {} (known keys: {})", node.is_table() ? "table" : "key", list));
  }
}

std::optional<TableView> find_table(const TableView& parent, std::string_view key) {
  const toml::node* node = parent.find(key);
  if (node == nullptr) return std::nullopt;
  const auto* tbl = node->as_table();
  if (tbl == nullptr)
    parent.fail(node, parent.path(key), fmt::format("expected a table, got {}", type_name(*node)));
  return TableView{parent.file, tbl, parent.path(key)};
}

TableView require_table(const TableView& parent, std::string_view key, std::string_view why = {}) {
  if (auto t = find_table(parent, key)) return *t;
  parent.fail(parent.where(), parent.path(key),
              why.empty() ? "missing required table" : fmt::format("missing required table ({})", why));
}

// Optional keys whose defaults are the struct's own member initializers.
template <class S>
struct RealKey {
  std::string_view key;
  Range range;
  double S::*field;
};
template <class S>
struct IntKey {
  std::string_view key;
  IntRange range;
  int S::*field;
};

template <class S, std::size_t N>
void read_optional(const TableView& t, S& s, const RealKey<S> (&keys)[N]) {
  for (const auto& k : keys) s.*k.field = get_number(t, k.key, k.range, s.*k.field);
}
template <class S, std::size_t N>
void read_optional(const TableView& t, S& s, const IntKey<S> (&keys)[N]) {
  for (const auto& k : keys) s.*k.field = get_int(t, k.key, k.range, s.*k.field);
}

// ---------------------------------------------------------------------------------------------
// The schema

constexpr EnumName<RootType> kRootNames[] = {{"hingeless", RootType::hingeless},
                                             {"articulated", RootType::articulated}};
constexpr EnumName<SectionKind> kSectionNames[] = {{"generic", SectionKind::generic},
                                                   {"boxbeam", SectionKind::boxbeam}};
constexpr EnumName<InflowModel> kInflowNames[] = {{"uniform", InflowModel::uniform},
                                                  {"drees", InflowModel::drees}};
constexpr EnumName<ReverseFlowModel> kReverseFlowNames[] = {{"linear", ReverseFlowModel::linear},
                                                            {"sign", ReverseFlowModel::sign}};
constexpr EnumName<TrimType> kTrimNames[] = {{"propulsive", TrimType::propulsive},
                                             {"wind_tunnel", TrimType::wind_tunnel},
                                             {"prescribed", TrimType::prescribed}};

RotorInput read_rotor(const TableView& t) {
  check_unknown_keys(
      t, {"blades", "hub_offset", "precone_deg", "root", "flap_spring", "lag_spring", "lag_damper"});
  RotorInput r;
  // Plausibility ranges: docs/input.md gives the reason for each.
  r.blades = require_int(t, "blades", {2, 12});
  r.hub_offset = get_number(t, "hub_offset", closed(0.0, 0.25), r.hub_offset);
  r.precone_deg = get_number(t, "precone_deg", closed(-10.0, 10.0), r.precone_deg);
  r.root = require_string_enum(t, "root", kRootNames);
  constexpr RealKey<RotorInput> kHinge[] = {{"flap_spring", closed(0.0, 10.0), &RotorInput::flap_spring},
                                            {"lag_spring", closed(0.0, 10.0), &RotorInput::lag_spring},
                                            {"lag_damper", closed(0.0, 1.0), &RotorInput::lag_damper}};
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

BladeProperties read_properties(const TableView& t, SectionKind section) {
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
    auto d = get_distribution(t, p.key, p.range, out.station.size());
    if (!d && need == Need::required) t.missing(p.key);
    out.*p.field = d ? std::move(*d) : Distribution{{p.fallback}};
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

BladeInput read_blade(const TableView& t) {
  check_unknown_keys(t, {"elements", "element_edges", "section", "properties", "boxbeam"});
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

  b.properties = read_properties(require_table(t, "properties"), b.section);
  if (b.section == SectionKind::boxbeam)
    b.boxbeam = read_boxbeam(box ? *box : require_table(t, "boxbeam", "section = \"boxbeam\""), b.elements);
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

AeroInput read_aero(const TableView& t) {
  check_unknown_keys(
      t, {"lock_number", "solidity", "chord", "cl_alpha", "cd0", "cm0", "inflow", "reverse_flow"});
  AeroInput a;
  a.lock_number = require_number(t, "lock_number", closed(kLockRange.first, kLockRange.second));
  a.solidity = require_number(t, "solidity", closed(0.01, 0.3));
  a.chord = require_number(t, "chord", closed(0.01, kMaxChord));
  constexpr RealKey<AeroInput> kOptional[] = {{"cl_alpha", closed(1.0, 10.0), &AeroInput::cl_alpha},
                                              {"cd0", closed(0.0, 0.1), &AeroInput::cd0},
                                              {"cm0", closed(-0.2, 0.2), &AeroInput::cm0}};
  read_optional(t, a, kOptional);
  a.inflow = get_string_enum(t, "inflow", kInflowNames).value_or(a.inflow);
  a.reverse_flow = get_string_enum(t, "reverse_flow", kReverseFlowNames).value_or(a.reverse_flow);
  return a;
}

FlightInput read_flight(const TableView& t) {
  check_unknown_keys(t, {"advance_ratio"});
  FlightInput f;
  f.advance_ratio = require_number(t, "advance_ratio", closed(0.0, 0.5));
  return f;
}

TrimInput read_trim(const TableView& t) {
  check_unknown_keys(t, {"type", "CW_over_sigma", "CT_over_sigma", "fuselage_drag", "cg_below_hub",
                         "theta0_deg", "theta1c_deg", "theta1s_deg", "shaft_tilt_deg", "inflow_ratio"});
  TrimInput tr;
  tr.type = require_string_enum(t, "type", kTrimNames);
  const std::optional<double> cw = find_number(t, "CW_over_sigma", open_closed(0.0, 0.2));
  const std::optional<double> ct = find_number(t, "CT_over_sigma", open_closed(0.0, 0.2));
  // The target each trim type needs, and the one that would contradict it.
  const auto need = [&](const std::optional<double>& v, std::string_view key, std::string_view type) {
    if (!v) t.missing(key, fmt::format("type = \"{}\"", type));
  };
  const auto forbid = [&](const std::optional<double>& v, std::string_view key, std::string_view type) {
    if (v) t.fail(t.find(key), t.path(key), fmt::format("not allowed with type = \"{}\"", type));
  };
  if (tr.type == TrimType::propulsive) {
    need(cw, "CW_over_sigma", "propulsive");
    forbid(ct, "CT_over_sigma", "propulsive");
  } else if (tr.type == TrimType::wind_tunnel) {
    need(ct, "CT_over_sigma", "wind_tunnel");
    forbid(cw, "CW_over_sigma", "wind_tunnel");
  }
  tr.CW_over_sigma = cw.value_or(tr.CW_over_sigma);
  tr.CT_over_sigma = ct.value_or(tr.CT_over_sigma);
  constexpr RealKey<TrimInput> kOptional[] = {
      {"fuselage_drag", closed(0.0, 0.1), &TrimInput::fuselage_drag},
      {"cg_below_hub", closed(-0.5, 1.0), &TrimInput::cg_below_hub},
      {"theta0_deg", closed(-20.0, 40.0), &TrimInput::theta0_deg},
      {"theta1c_deg", closed(-30.0, 30.0), &TrimInput::theta1c_deg},
      {"theta1s_deg", closed(-30.0, 30.0), &TrimInput::theta1s_deg},
      {"shaft_tilt_deg", closed(-30.0, 30.0), &TrimInput::shaft_tilt_deg},
      {"inflow_ratio", closed(-0.5, 0.5), &TrimInput::inflow_ratio}};
  read_optional(t, tr, kOptional);
  return tr;
}

AnalysisInput read_analysis(const TableView& t) {
  check_unknown_keys(t, {"modes", "time_elements", "time_order", "stability_modes", "floquet_steps",
                         "structural_damping", "tolerance", "max_iterations", "max_run_seconds"});
  AnalysisInput a;
  constexpr IntKey<AnalysisInput> kInts[] = {{"modes", {1, 40}, &AnalysisInput::modes},
                                             {"time_elements", {1, 100}, &AnalysisInput::time_elements},
                                             {"time_order", {1, 8}, &AnalysisInput::time_order},
                                             {"floquet_steps", {4, 1024}, &AnalysisInput::floquet_steps},
                                             {"stability_modes", {1, 40}, &AnalysisInput::stability_modes},
                                             {"max_iterations", {1, 200}, &AnalysisInput::max_iterations}};
  constexpr RealKey<AnalysisInput> kReals[] = {
      {"structural_damping", closed(0.0, 0.5), &AnalysisInput::structural_damping},
      {"tolerance", closed(1e-13, 1e-3), &AnalysisInput::tolerance},
      {"max_run_seconds", closed(0.1, 86400.0), &AnalysisInput::max_run_seconds}};
  read_optional(t, a, kInts);
  read_optional(t, a, kReals);
  return a;
}

// "file:line: key" of a node, for problems found after reading (OptimizationInput::at).
std::string where_of(const TableView& t, const toml::node* n, const std::string& key) {
  const auto line = n != nullptr ? n->source().begin.line : 0u;
  return line > 0 ? fmt::format("{}:{}: {}", t.file, line, key) : fmt::format("{}: {}", t.file, key);
}

OptimizationInput read_optimization(const TableView& t) {
  check_unknown_keys(t, {"optimizer", "sensitivity", "max_iterations", "ftol_rel", "ftol_abs", "stability",
                         "frequencies", "autorotation"});
  OptimizationInput o;
  o.given = true;
  const auto one_of = [&](std::string_view key, std::vector<std::string_view> names, std::string& out) {
    const toml::node* n = t.find(key);
    if (n == nullptr) return;
    const auto* s = n->as_string();
    if (s == nullptr) t.fail(n, t.path(key), fmt::format("expected a string, got {}", type_name(*n)));
    if (std::find(names.begin(), names.end(), s->get()) == names.end()) {
      std::string list;
      for (auto v : names) list += fmt::format("{}\"{}\"", list.empty() ? "" : ", ", v);
      t.fail(n, t.path(key), fmt::format("unknown value \"{}\" (known: {})", s->get(), list));
    }
    out = s->get();
  };
  one_of("optimizer", {"slsqp", "ccsaq", "ipopt"}, o.optimizer);
  one_of("sensitivity", {"direct", "adjoint", "auto", "fd"}, o.sensitivity);
  o.max_iterations = get_int(t, "max_iterations", {1, 500}, o.max_iterations);
  o.ftol_rel = get_number(t, "ftol_rel", closed(1e-12, 0.5), o.ftol_rel);
  o.ftol_abs = get_number(t, "ftol_abs", closed(0.0, 1.0), o.ftol_abs);

  // A label: a rotating mode's name, 1L, 2F, 3T, 1A ... (the analysis checks that it exists).
  const auto label_of = [&](const TableView& v, const toml::node* n, const std::string& key,
                            std::string_view text) {
    const bool ok = text.size() >= 2 && std::all_of(text.begin(), text.end() - 1, ::isdigit) &&
                    text.front() != '0' &&
                    std::string_view("LFTA").find(text.back()) != std::string_view::npos;
    if (!ok) v.fail(n, key, fmt::format("\"{}\" is not a mode label (e.g. 1L, 1F, 2T, 1A)", text));
    return std::string(text);
  };
  if (const std::optional<TableView> st = find_table(t, "stability")) {
    check_unknown_keys(*st, {"roots", "margin"});
    const toml::node* rn = st->find("roots");
    if (rn == nullptr) st->missing("roots");
    const auto* roots = rn->as_array();
    if (roots == nullptr || roots->empty())
      st->fail(rn, st->path("roots"), "expected a non-empty array of root labels");
    for (std::size_t i = 0; i < roots->size(); ++i) {
      const toml::node& n = (*roots)[i];
      const std::string key = fmt::format("{}[{}]", st->path("roots"), i);
      const auto* s = n.as_string();
      if (s == nullptr) st->fail(&n, key, fmt::format("expected a string, got {}", type_name(n)));
      const std::string label = label_of(*st, &n, key, s->get());
      for (const auto& prev : o.stability)
        if (prev.label == label) st->fail(&n, key, fmt::format("root {} is listed twice", label));
      o.stability.push_back({label, 0.0, where_of(*st, &n, key)});
    }
    if (const toml::node* mn = st->find("margin")) {
      const Numbers m = read_numbers(*st, *mn, st->path("margin"), closed(0.0, 0.5), true);
      if (m.is_array && m.values.size() != o.stability.size())
        st->fail(
            mn, st->path("margin"),
            fmt::format("expected one margin per root ({}), got {}", o.stability.size(), m.values.size()));
      for (std::size_t i = 0; i < o.stability.size(); ++i)
        o.stability[i].margin = m.is_array ? m.values[i] : m.values[0];
    }
  }
  if (const std::optional<TableView> fr = find_table(t, "frequencies")) {
    for (auto&& [k, node] : *fr->table) {
      const std::string key = fr->path(k.str());
      const std::string label = label_of(*fr, &node, key, k.str());
      const Numbers w = read_numbers(*fr, node, key, open_closed(0.0, 100.0), false);
      if (w.values.size() != 2)
        fr->fail(&node, key,
                 fmt::format("expected [lower, upper] per rev, 2 numbers (got {})", w.values.size()));
      if (!(w.values[0] < w.values[1]))
        fr->fail(&node, key,
                 fmt::format("lower bound {} must be below the upper bound {}", w.values[0], w.values[1]));
      o.frequencies.push_back({label, w.values[0], w.values[1], where_of(*fr, &node, key)});
    }
  }
  if (const std::optional<TableView> ar = find_table(t, "autorotation")) {
    check_unknown_keys(*ar, {"minimum"});
    const toml::node* mn = ar->find("minimum");
    if (mn == nullptr) ar->missing("minimum", "I/I_b >= minimum");
    o.autorotation_minimum = as_number(*ar, *mn, ar->path("minimum"), open_closed(0.0, 2.0));
    o.autorotation_at = where_of(*ar, mn, ar->path("minimum"));
  }
  return o;
}

// The node that `dotted_key` ("a.b", "a.b[2]") names, or the nearest enclosing one that exists.
const toml::node* locate(const toml::table& root, std::string key) {
  while (!key.empty()) {
    if (const toml::node* n = root.at_path(key).node()) return n;
    const auto cut = key.find_last_of(".[");
    key.resize(cut == std::string::npos ? 0 : cut);
  }
  return nullptr;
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
  toml::table root;
  try {
    root = toml::parse(std::string_view{toml_text}, std::string_view{name});
  } catch (const toml::parse_error& e) {
    const auto line = e.source().begin.line;
    const std::string where = line > 0 ? fmt::format("{}:{}", name, line) : name;
    throw InputError(one_line(fmt::format("{}: {}", where, e.description())));
  }

  const TableView top{name, &root, ""};
  check_unknown_keys(top, {"rotor", "blade", "design", "design_variables", "aero", "flight", "trim",
                           "analysis", "optimization"});
  CaseInput c;
  c.path = name;
  c.rotor = read_rotor(require_table(top, "rotor"));
  c.blade = read_blade(require_table(top, "blade"));
  c.design = read_design(find_table(top, "design"), c.blade);
  c.design_variables = read_design_variables(find_table(top, "design_variables"), c.blade);
  if (auto t = find_table(top, "aero")) c.aero = read_aero(*t);
  if (auto t = find_table(top, "flight")) c.flight = read_flight(*t);
  if (auto t = find_table(top, "trim")) c.trim = read_trim(*t);
  if (auto t = find_table(top, "analysis")) c.analysis = read_analysis(*t);
  if (auto t = find_table(top, "optimization")) c.optimization = read_optimization(*t);
  if (auto p = find_implausible(c)) top.fail(locate(root, p->key), p->key, p->problem);
  return c;
}

CaseInput read_case(const std::string& path) {
  const auto cannot_read = [&](const std::string& why) {
    return InputError(one_line(fmt::format("{}: cannot read file ({})", path, why)));
  };
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw cannot_read("it is a directory");
  // Only regular files: a FIFO or a device (/dev/zero) would block or never end.
  const auto status = std::filesystem::status(path, ec);
  if (!ec && status.type() != std::filesystem::file_type::regular) throw cannot_read("not a regular file");
  constexpr std::uintmax_t kMaxBytes = 100u << 20;
  if (!ec) {
    const std::uintmax_t size = std::filesystem::file_size(path, ec);
    if (!ec && size > kMaxBytes)
      throw cannot_read(
          fmt::format("{} bytes, more than the {} MiB a case file may have", size, kMaxBytes >> 20));
  }
  errno = 0;
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    const int err = errno;
    throw cannot_read(err != 0 ? std::generic_category().message(err) : "cannot open");
  }
  std::string text{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  if (in.bad()) throw cannot_read("read error");
  return parse_case(text, path);
}

}  // namespace rotoropt::input
