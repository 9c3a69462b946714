// The typed TOML reader (toml_reader.hpp): every message is one line naming file, line, key, problem.
#include "rotoropt/input/toml_reader.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <system_error>

#include "rotoropt/core/errors.hpp"

namespace rotoropt::input::reader {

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

void TableView::fail(const toml::node* at, std::string_view dotted_key, std::string_view problem) const {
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

void TableView::missing(std::string_view key, std::string_view why) const {
  fail(where(), path(key),
       why.empty() ? "missing required key" : fmt::format("missing required key ({})", why));
}

// ---------------------------------------------------------------------------------------------
// Value ranges

std::string Range::describe() const {
  if (std::isinf(hi)) {
    if (lo == 0.0 && !lo_closed) return "must be positive";
    return fmt::format("must be {} {}", lo_closed ? ">=" : ">", lo);
  }
  if (std::isinf(lo)) return fmt::format("must be {} {}", hi_closed ? "<=" : "<", hi);
  return fmt::format("must be in {}{}, {}{}", lo_closed ? '[' : '(', lo, hi, hi_closed ? ']' : ')');
}

std::string IntRange::describe(std::int64_t v) const {
  if (hi == INT_MAX && v < lo) return fmt::format("must be >= {}", lo);
  return fmt::format("must be between {} and {}", lo, hi);
}

// ---------------------------------------------------------------------------------------------
// One key of one table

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

std::optional<std::vector<double>> get_at_stations(const TableView& t, std::string_view key, Range range,
                                                   std::size_t n_station) {
  const toml::node* node = t.find(key);
  if (node == nullptr) return std::nullopt;
  Numbers d = read_numbers(t, *node, t.path(key), range, true);
  if (d.is_array && d.values.size() != n_station)
    t.fail(node, d.key,
           fmt::format("expected {} values (one per station), got {}", n_station, d.values.size()));
  return std::move(d.values);
}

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

// ---------------------------------------------------------------------------------------------
// Tables

void check_unknown_keys(const TableView& t, const std::vector<std::string_view>& known) {
  if (t.under != nullptr) return;  // a layered view: its tables are checked by its reader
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

TableView require_table(const TableView& parent, std::string_view key, std::string_view why) {
  if (auto t = find_table(parent, key)) return *t;
  parent.fail(parent.where(), parent.path(key),
              why.empty() ? "missing required table" : fmt::format("missing required table ({})", why));
}

std::string where_of(const TableView& t, const toml::node* n, const std::string& key) {
  const auto line = n != nullptr ? n->source().begin.line : 0u;
  return line > 0 ? fmt::format("{}:{}: {}", t.file, line, key) : fmt::format("{}: {}", t.file, key);
}

const toml::node* locate(const toml::table& root, std::string key) {
  while (!key.empty()) {
    if (const toml::node* n = root.at_path(key).node()) return n;
    const auto cut = key.find_last_of(".[");
    key.resize(cut == std::string::npos ? 0 : cut);
  }
  return nullptr;
}

// ---------------------------------------------------------------------------------------------
// Documents

toml::table parse_document(const std::string& text, const std::string& name) {
  try {
    return toml::parse(std::string_view{text}, std::string_view{name});
  } catch (const toml::parse_error& e) {
    const auto line = e.source().begin.line;
    const std::string where = line > 0 ? fmt::format("{}:{}", name, line) : name;
    throw InputError(one_line(fmt::format("{}: {}", where, e.description())));
  }
}

std::string read_text_file(const std::string& path, std::uintmax_t max_bytes) {
  const auto cannot_read = [&](const std::string& why) {
    return InputError(one_line(fmt::format("{}: cannot read file ({})", path, why)));
  };
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw cannot_read("it is a directory");
  // Only regular files: a FIFO or a device (/dev/zero) would block or never end.
  const auto status = std::filesystem::status(path, ec);
  if (!ec && status.type() != std::filesystem::file_type::regular) throw cannot_read("not a regular file");
  if (!ec) {
    const std::uintmax_t size = std::filesystem::file_size(path, ec);
    if (!ec && size > max_bytes)
      throw cannot_read(
          fmt::format("{} bytes, more than the {} MiB a case file may have", size, max_bytes >> 20));
  }
  errno = 0;
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    const int err = errno;
    throw cannot_read(err != 0 ? std::generic_category().message(err) : "cannot open");
  }
  std::string text{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  if (in.bad()) throw cannot_read("read error");
  return text;
}

}  // namespace rotoropt::input::reader
