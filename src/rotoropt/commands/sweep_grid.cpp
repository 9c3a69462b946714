#include "rotoropt/commands/sweep_grid.hpp"

#include "rotoropt/stability/multiblade.hpp"

#include <fmt/format.h>
#include <toml++/toml.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <optional>
#include <sstream>
#include <string_view>

#include "rotoropt/core/errors.hpp"
#include "rotoropt/input/toml_reader.hpp"

namespace rotoropt::commands::sweep_grid {

namespace {

// Keys of one table of which at most one may be given: setting one removes the other.
struct ExclusivePair {
  std::string_view table, a, b;
};
constexpr ExclusivePair kExclusive[] = {{"flight", "advance_ratio", "flight_speed"}};
// The keys of a flight condition that belong to [flight]; the others (but name and weight) are [trim]'s.
constexpr std::string_view kFlightKeys[] = {"advance_ratio", "flight_speed"};

void drop_partner(toml::table& table, std::string_view table_name, std::string_view key) {
  for (const ExclusivePair& p : kExclusive) {
    if (p.table != table_name) continue;
    if (key == p.a) table.erase(p.b);
    if (key == p.b) table.erase(p.a);
  }
}

// The number in `text` (all of it, finite); nullopt otherwise.
std::optional<double> number(std::string text) {
  text.erase(0, text.find_first_not_of(" \t"));
  text.erase(text.find_last_not_of(" \t") + 1);
  if (text.empty()) return std::nullopt;
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (end != text.c_str() + text.size() || !std::isfinite(v)) return std::nullopt;
  return v;
}

bool is_name(std::string_view s) {
  return !s.empty() && std::all_of(s.begin(), s.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' || c == '-';
  });
}

// "a.b.c[3]" → tables {"a", "b"}, key "c", index 3 (-1: none).
struct KeyPath {
  std::vector<std::string> tables;
  std::string key;
  long index = -1;
};
KeyPath split_key(const std::string& dotted) {
  KeyPath p;
  std::string last = dotted;
  if (const auto open = dotted.find('['); open != std::string::npos) {
    const std::string inside = dotted.substr(open + 1, dotted.size() - open - 2);
    if (dotted.back() != ']' || inside.empty() ||
        !std::all_of(inside.begin(), inside.end(), [](char c) { return c >= '0' && c <= '9'; }) ||
        inside.size() > 6)
      throw InputError("expected an index of the form key[k] with k = 0, 1, ... at the end of the key");
    p.index = std::stol(inside);
    last = dotted.substr(0, open);
  }
  std::size_t begin = 0;
  while (true) {
    const std::size_t dot = last.find('.', begin);
    const std::string part = last.substr(begin, dot == std::string::npos ? std::string::npos : dot - begin);
    if (!is_name(part))
      throw InputError("expected a dotted case key, e.g. flight.advance_ratio or design.m_ns[3]");
    if (dot == std::string::npos) {
      p.key = part;
      break;
    }
    p.tables.push_back(part);
    begin = dot + 1;
  }
  if (p.tables.empty()) throw InputError("expected a key of a table (table.key), e.g. flight.advance_ratio");
  return p;
}

// A TOML value holding `v`: an integer if it is one (and exactly representable), else a float.
void put_number(toml::table& table, const std::string& key, double v) {
  if (v == std::floor(v) && std::abs(v) < 9.0e15)
    table.insert_or_assign(key, static_cast<std::int64_t>(v));
  else
    table.insert_or_assign(key, v);
}

}  // namespace

Parameter parse_parameter(const std::string& text) {
  const auto fail = [&](const std::string& problem) {
    return InputError(input::reader::one_line(fmt::format("--parameter {}: {}", text, problem)));
  };
  const std::size_t eq = text.find('=');
  if (eq == std::string::npos) throw fail("expected KEY=START:STOP:STEP or KEY=v1,v2,...");
  Parameter p;
  p.key = text.substr(0, eq);
  try {
    split_key(p.key);
  } catch (const InputError& e) {
    throw fail(e.what());
  }
  const std::string grid = text.substr(eq + 1);
  if (grid.find(':') != std::string::npos) {
    std::vector<std::optional<double>> parts;
    std::size_t begin = 0;
    while (true) {
      const std::size_t colon = grid.find(':', begin);
      parts.push_back(
          number(grid.substr(begin, colon == std::string::npos ? std::string::npos : colon - begin)));
      if (colon == std::string::npos) break;
      begin = colon + 1;
    }
    if (parts.size() != 3 || !parts[0] || !parts[1] || !parts[2])
      throw fail("expected START:STOP:STEP, three finite numbers");
    const double start = *parts[0], stop = *parts[1], step = *parts[2];
    if (!(step > 0.0)) throw fail(fmt::format("STEP must be positive (got {})", step));
    if (stop < start) throw fail(fmt::format("STOP {} is below START {}", stop, start));
    // Inclusive of STOP within 1e-9 STEP of round-off.
    const double intervals = std::floor((stop - start) / step + 1e-9);
    if (!std::isfinite(intervals) || intervals + 1.0 > static_cast<double>(kMaxPoints))
      throw fail(
          std::isfinite(intervals)
              ? fmt::format("{:.0f} values, more than the {} a sweep may have", intervals + 1.0, kMaxPoints)
              : fmt::format("more than the {} values a sweep may have", kMaxPoints));
    const auto n = static_cast<std::size_t>(intervals) + 1;
    for (std::size_t i = 0; i < n; ++i) p.values.push_back(start + static_cast<double>(i) * step);
    return p;
  }
  std::size_t begin = 0;
  while (true) {
    const std::size_t comma = grid.find(',', begin);
    const std::string item =
        grid.substr(begin, comma == std::string::npos ? std::string::npos : comma - begin);
    const std::optional<double> v = number(item);
    if (!v) throw fail(fmt::format("\"{}\" is not a finite number", item));
    p.values.push_back(*v);
    if (p.values.size() > kMaxPoints)
      throw fail(fmt::format("more than the {} values a sweep may have", kMaxPoints));
    if (comma == std::string::npos) break;
    begin = comma + 1;
  }
  return p;
}

std::size_t grid_size(const std::vector<Parameter>& parameters) {
  std::size_t n = 1;
  for (std::size_t i = 0; i < parameters.size(); ++i) {
    for (std::size_t j = 0; j < i; ++j)
      if (parameters[j].key == parameters[i].key)
        throw InputError(fmt::format("--parameter {}: given twice", parameters[i].key));
    n *= parameters[i].values.size();
    if (n > kMaxPoints)
      throw InputError(
          fmt::format("--parameter: more than {} points in the grid (the product of the "
                      "parameters' value counts)",
                      kMaxPoints));
  }
  return n;
}

std::vector<double> grid_point(const std::vector<Parameter>& parameters, std::size_t index) {
  std::vector<double> v(parameters.size());
  for (std::size_t k = parameters.size(); k-- > 0;) {
    const std::size_t n = parameters[k].values.size();
    v[k] = parameters[k].values[index % n];
    index /= n;
  }
  return v;
}

std::string multiblade_column(const std::string& label, const std::string& multiblade, int harmonic,
                              int blades) {
  return stability::multiblade_root_name(label, multiblade, harmonic, blades);
}

struct CaseDocument::Impl {
  toml::table root;
};

CaseDocument::CaseDocument(const std::string& text, const std::string& name)
    : impl_(std::make_unique<Impl>(Impl{input::reader::parse_document(text, name)})) {}
CaseDocument::~CaseDocument() = default;
CaseDocument::CaseDocument(const CaseDocument& other) : impl_(std::make_unique<Impl>(*other.impl_)) {}
CaseDocument& CaseDocument::operator=(const CaseDocument& other) {
  if (this != &other) impl_ = std::make_unique<Impl>(*other.impl_);
  return *this;
}

std::vector<std::string> CaseDocument::condition_names() const {
  std::vector<std::string> names;
  const toml::array* conditions = impl_->root["flight_conditions"].as_array();
  if (conditions == nullptr) return names;
  for (const toml::node& n : *conditions) {
    const toml::table* t = n.as_table();
    const auto name = t ? (*t)["name"].value<std::string>() : std::nullopt;
    names.push_back(name.value_or("(unnamed)"));
  }
  return names;
}

void CaseDocument::merge_condition(const std::string& name) {
  toml::table& root = impl_->root;
  const std::vector<std::string> names = condition_names();
  std::string known;
  for (const std::string& n : names) known += fmt::format("{}{}", known.empty() ? "" : ", ", n);
  const auto at = std::find(names.begin(), names.end(), name);
  if (at == names.end())
    throw InputError(fmt::format("--condition {}: no such flight condition (the case has: {})", name,
                                 known.empty() ? "none" : known));
  const toml::table& condition = *(*root["flight_conditions"].as_array())[at - names.begin()].as_table();
  for (auto&& [k, v] : condition) {
    const std::string_view key = k.str();
    if (key == "name" || key == "weight") continue;
    const bool is_flight =
        std::find(std::begin(kFlightKeys), std::end(kFlightKeys), key) != std::end(kFlightKeys);
    const std::string_view table_name = is_flight ? "flight" : "trim";
    if (!root.contains(table_name)) root.insert(table_name, toml::table{});
    toml::table* table = root[table_name].as_table();
    if (table == nullptr)
      throw InputError(fmt::format("--condition {}: [{}] is not a table", name, table_name));
    drop_partner(*table, table_name, key);
    table->insert_or_assign(key, v);
  }
  root.erase("flight_conditions");
  // A sweep analyses, it does not optimise: [optimization] goes too, since its constraints may name
  // the conditions that are gone.
  root.erase("optimization");
}

void CaseDocument::set(const std::string& dotted, double value) {
  const KeyPath p = split_key(dotted);
  toml::table* table = &impl_->root;
  std::string where;
  for (const std::string& name : p.tables) {
    where += (where.empty() ? "" : ".") + name;
    if (!table->contains(name)) table->insert(name, toml::table{});
    table = (*table)[name].as_table();
    if (table == nullptr) throw InputError(fmt::format("{} is not a table", where));
  }
  drop_partner(*table, where, p.key);
  toml::node* node = table->get(p.key);
  if (node != nullptr && (node->is_table() || node->is_array_of_tables()))
    throw InputError("is a table, not a number");
  if (node != nullptr && node->is_string()) throw InputError("is a string, not a number");
  if (p.index < 0) {
    put_number(*table, p.key, value);
    return;
  }
  if (node == nullptr) throw InputError(fmt::format("is not in the case file: give {} to index it", p.key));
  if (!node->is_array()) {
    // A number for every element: one value per element first.
    const auto elements = impl_->root.at_path("blade.elements").value<std::int64_t>();
    if (!elements || *elements < 1)
      throw InputError("cannot expand to one value per element: blade.elements is not given");
    toml::array per_element;
    for (std::int64_t e = 0; e < *elements; ++e) per_element.push_back(*node);
    table->insert_or_assign(p.key, std::move(per_element));
    node = table->get(p.key);
  }
  toml::array& array = *node->as_array();
  if (static_cast<std::size_t>(p.index) >= array.size())
    throw InputError(fmt::format("index {} out of range (the array has {} values)", p.index, array.size()));
  if (value == std::floor(value) && std::abs(value) < 9.0e15)
    array.replace(array.begin() + p.index, static_cast<std::int64_t>(value));
  else
    array.replace(array.begin() + p.index, value);
}

std::string CaseDocument::text() const {
  std::ostringstream out;
  out << impl_->root << "\n";
  return out.str();
}

}  // namespace rotoropt::commands::sweep_grid
