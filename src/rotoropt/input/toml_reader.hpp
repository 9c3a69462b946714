// A typed reader of TOML documents: key paths, types, ranges, and one-line error messages
// "<file>:<line>: <dotted.key>: <problem>" (":<line>" omitted when toml++ does not know it), thrown
// as rotoropt::InputError. It knows nothing of rotors: the case schema (case_input.cpp,
// case_schema_analysis.cpp) is written with it. Internal to the library (toml++ is a private
// dependency): include it from source files only.
#pragma once

#include <fmt/format.h>
#include <toml++/toml.h>

#include <algorithm>
#include <climits>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace rotoropt::input::reader {

// `s` with every line break replaced by a space (messages are one line).
std::string one_line(std::string s);
// "a table", "an integer", ...: the TOML type of `node`, for messages.
std::string_view type_name(const toml::node& node);

// A read-only view of one TOML table with its dotted name ("" for the document root).
struct TableView {
  std::string_view file;
  const toml::table* table = nullptr;
  std::string name;

  // A layered view (a flight condition over [flight] and [trim]): the keys of `under` show through
  // where this table has none, except the `hidden` ones; each key keeps its own table's name. The
  // keys of both tables are checked by the caller (check_unknown_keys skips a layered view).
  const TableView* under = nullptr;
  std::vector<std::string_view> hidden{};

  bool shows_through(std::string_view key) const {
    return under != nullptr && table->get(key) == nullptr &&
           std::find(hidden.begin(), hidden.end(), key) == hidden.end();
  }
  const toml::node* find(std::string_view key) const {
    if (const toml::node* n = table->get(key)) return n;
    return shows_through(key) ? under->find(key) : nullptr;
  }
  std::string path(std::string_view key) const {
    if (shows_through(key) && under->find(key) != nullptr) return under->path(key);
    return name.empty() ? std::string(key) : fmt::format("{}.{}", name, key);
  }
  // The node whose line locates a problem with the table as a whole (none for the root).
  const toml::node* where() const { return name.empty() ? nullptr : table; }

  // Throws InputError "<file>:<line of at>: <dotted_key>: <problem>".
  [[noreturn]] void fail(const toml::node* at, std::string_view dotted_key, std::string_view problem) const;
  [[noreturn]] void missing(std::string_view key, std::string_view why = {}) const;
};

// ---------------------------------------------------------------------------------------------
// Value ranges

inline constexpr double kInf = std::numeric_limits<double>::infinity();

// An interval of allowed real values; an infinite bound is no bound.
struct Range {
  double lo = -kInf;
  double hi = kInf;
  bool lo_closed = false;
  bool hi_closed = false;

  bool contains(double v) const { return (lo_closed ? v >= lo : v > lo) && (hi_closed ? v <= hi : v < hi); }
  std::string describe() const;
};

inline constexpr Range kAny{};
// A closed interval [lo, hi]; (lo, hi] with open_closed.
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

  std::string describe(std::int64_t v) const;
};

// ---------------------------------------------------------------------------------------------
// One key of one table

// The number in `node` (TOML integer or float), finite and within `range`.
double as_number(const TableView& t, const toml::node& node, std::string_view key, Range range);
std::optional<double> find_number(const TableView& t, std::string_view key, Range range);
// An optional number with its default.
double get_number(const TableView& t, std::string_view key, Range range, double fallback);
double require_number(const TableView& t, std::string_view key, Range range);

std::optional<int> find_int(const TableView& t, std::string_view key, IntRange range);
int get_int(const TableView& t, std::string_view key, IntRange range, int fallback);
int require_int(const TableView& t, std::string_view key, IntRange range);

// A string that must be one of a list of names, each with its value.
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

// The numbers of `node`: an array of numbers, or (with `allow_scalar`) one number.
Numbers read_numbers(const TableView& t, const toml::node& node, std::string key, Range range,
                     bool allow_scalar);
// A strictly increasing array of numbers from exactly 0 to exactly 1 (a grid on [0, 1]).
std::vector<double> read_grid(const TableView& t, std::string_view key);
// A number, or an array of `n_station` values (one per station of a grid).
std::optional<std::vector<double>> get_at_stations(const TableView& t, std::string_view key, Range range,
                                                   std::size_t n_station);
// A number (every element) or an array of one value per element; broadcast to `elements` values.
std::optional<Numbers> get_per_element(const TableView& t, std::string_view key, Range range, int elements);
Numbers require_per_element(const TableView& t, std::string_view key, Range range, int elements);

// ---------------------------------------------------------------------------------------------
// Tables

// Fails on the first key of `t` not in `known` (listing the known keys).
void check_unknown_keys(const TableView& t, const std::vector<std::string_view>& known);
std::optional<TableView> find_table(const TableView& parent, std::string_view key);
TableView require_table(const TableView& parent, std::string_view key, std::string_view why = {});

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

// "file:line: key" of a node, for problems found after reading.
std::string where_of(const TableView& t, const toml::node* n, const std::string& key);

// The node that `dotted_key` ("a.b", "a.b[2]") names, or the nearest enclosing one that exists.
const toml::node* locate(const toml::table& root, std::string key);

// ---------------------------------------------------------------------------------------------
// Documents

// The TOML document in `text`; a syntax error is InputError "<name>:<line>: <description>".
toml::table parse_document(const std::string& text, const std::string& name);
// The text of the file at `path`, a regular file of at most `max_bytes`; otherwise InputError
// "<path>: cannot read file (<why>)".
std::string read_text_file(const std::string& path, std::uintmax_t max_bytes);

}  // namespace rotoropt::input::reader
