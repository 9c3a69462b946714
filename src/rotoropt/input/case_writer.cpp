#include "rotoropt/input/case_writer.hpp"

#include <fmt/format.h>

#include <toml++/toml.h>
#include <algorithm>
#include <cmath>
#include <map>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "rotoropt/core/errors.hpp"
#include "rotoropt/input/toml_reader.hpp"

namespace rotoropt::input {

namespace {

// The shortest decimal that reads back as x (fmt's "{}"), always a TOML float: 1.0 is "1.0", not the
// TOML integer "1".
std::string toml_float(double x) {
  std::string s = fmt::format("{}", x);
  if (s.find_first_of(".eE") == std::string::npos) s += ".0";
  return s;
}

bool uniform(const std::vector<double>& v) {
  return std::all_of(v.begin(), v.end(), [&](double x) { return x == v.front(); });
}

// A per-element value: one number when uniform, else the array.
std::string toml_values(const std::vector<double>& v) {
  if (uniform(v)) return toml_float(v.front());
  std::string s = "[";
  for (std::size_t i = 0; i < v.size(); ++i) s += (i == 0 ? "" : ", ") + toml_float(v[i]);
  return s + "]";
}

std::optional<double> number_of(const toml::node& n) {
  if (const auto* i = n.as_integer()) return static_cast<double>(i->get());
  if (const auto* f = n.as_floating_point()) return f->get();
  return std::nullopt;
}

// The byte offsets of toml++ source positions (lines from 1; columns from 1, counted in code points).
class SourceText {
 public:
  explicit SourceText(const std::string& text) : text_(text) {
    const std::size_t start = text.rfind("\xEF\xBB\xBF", 0) == 0 ? 3 : 0;  // toml++ skips a BOM
    line_start_.push_back(start);
    for (std::size_t i = start; i < text.size(); ++i)
      if (text[i] == '\n') line_start_.push_back(i + 1);
  }
  std::size_t start() const { return line_start_.front(); }
  std::size_t line_begin(toml::source_index line) const {
    if (line < 1 || line > line_start_.size())
      throw std::logic_error(fmt::format("case_with_design: no line {} in the case text", line));
    return line_start_[line - 1];
  }
  std::size_t offset(const toml::source_position& p) const {
    std::size_t i = line_begin(p.line);
    for (toml::source_index col = 1; col < p.column; ++col) {
      if (i >= text_.size() || text_[i] == '\n')
        throw std::logic_error(fmt::format("case_with_design: no column {} on line {}", p.column, p.line));
      ++i;
      while (i < text_.size() && (static_cast<unsigned char>(text_[i]) & 0xC0) == 0x80) ++i;
    }
    return i;
  }
  // Just after line `line`'s line break (the end of the text on the last line).
  std::size_t after_line(toml::source_index line) const {
    return line < line_start_.size() ? line_start_[line] : text_.size();
  }
  std::size_t offset_after(const toml::node& n) const { return offset(n.source().end); }

 private:
  const std::string& text_;
  std::vector<std::size_t> line_start_;
};

// Replace text[begin, end) by `text`; insertions (begin == end) at one offset keep their order.
struct Edit {
  std::size_t begin = 0, end = 0;
  std::string text;
};

std::string apply_edits(const std::string& text, std::vector<Edit> edits) {
  std::stable_sort(edits.begin(), edits.end(),
                   [](const Edit& a, const Edit& b) { return a.begin < b.begin; });
  std::string out;
  std::size_t at = 0;
  for (const Edit& e : edits) {
    if (e.begin < at || e.end < e.begin || e.end > text.size())
      throw std::logic_error("case_with_design: overlapping edits of the case text");
    out.append(text, at, e.begin - at);
    out += e.text;
    at = e.end;
  }
  out.append(text, at, std::string::npos);
  return out;
}

// One key the design sets: where it lives, what the input makes it (its default when absent) and the
// new values, one per element.
struct DesignKey {
  std::string table;  // dotted path: "design" or "blade.boxbeam"
  std::string key;
  std::vector<double> input;  // empty: the key is not in the input (baseline_ keys)
  std::vector<double> values;
};

// The values of a per-element key (a number, or an array of one number per element); nullopt if it
// is neither.
std::optional<std::vector<double>> per_element(const toml::node& n, int elements) {
  if (auto x = number_of(n)) return std::vector<double>(static_cast<std::size_t>(elements), *x);
  const auto* a = n.as_array();
  if (a == nullptr || static_cast<int>(a->size()) != elements) return std::nullopt;
  std::vector<double> v;
  for (const toml::node& e : *a) {
    auto x = number_of(e);
    if (!x) return std::nullopt;
    v.push_back(*x);
  }
  return v;
}

const toml::table* table_at(const toml::table& root, const std::string& path) {
  return root.at_path(path).as_table();
}

// D with each free variable within round-off of a bound set to the bound (kBoundRoundOff).
Eigen::VectorXd at_bounds(const CaseInput& c, const Eigen::VectorXd& D) {
  Eigen::VectorXd out = D;
  const DesignVariablesInput dv = design_variables_of(c);
  for (int e1 : dv.elements) {
    if (e1 < 1 || e1 > c.blade.elements)
      throw std::invalid_argument(
          fmt::format("case_with_design: design element {} is not in 1..{}", e1, c.blade.elements));
    for (int j : dv.variables) {
      double& x = out[kDesignPerElement * (e1 - 1) + j];
      const double lo = dv.lower[j], hi = dv.upper[j], tol = kBoundRoundOff * (hi - lo);
      if (std::abs(x - lo) <= tol)
        x = lo;
      else if (std::abs(x - hi) <= tol)
        x = hi;
    }
  }
  return out;
}

std::vector<DesignKey> design_keys(const CaseInput& c, const Eigen::VectorXd& D) {
  const int n = c.blade.elements;
  const bool box = c.blade.section == SectionKind::boxbeam;
  const DesignVariableNames& names = design_variable_names(c.blade.section);
  const DesignInput& d = c.design;
  const std::vector<double>* input[kDesignPerElement] = {&d.m_ns,      &d.y_ns,      &d.y0,
                                                         &d.EIy_scale, &d.EIz_scale, &d.GJ_scale};
  if (box) {
    if (!c.blade.boxbeam) throw std::invalid_argument("case_with_design: a box-beam case without its box");
    const BoxBeamInput& b = *c.blade.boxbeam;
    input[2] = &b.b_s, input[3] = &b.h_s, input[4] = &b.t_b, input[5] = &b.t_h;
  }
  std::vector<DesignKey> keys;
  bool box_changes = false;
  for (int j = 0; j < kDesignPerElement; ++j) {
    DesignKey k;
    k.table = box && j >= 2 ? "blade.boxbeam" : "design";
    k.key = names[j];
    k.input = *input[j];
    if (static_cast<int>(k.input.size()) != n)
      throw std::invalid_argument(
          fmt::format("case_with_design: {} has {} values, expected {}", k.key, k.input.size(), n));
    for (int e = 0; e < n; ++e) k.values.push_back(D[kDesignPerElement * e + j]);
    box_changes = box_changes || (box && j >= 2 && k.values != k.input);
    keys.push_back(std::move(k));
  }
  if (box && box_changes && c.blade.boxbeam->baseline_b_s.empty()) {
    // The initial spar stays the baseline (m0, I_b of Eq. 6) of the blade with the new dimensions.
    const BoxBeamInput& b = *c.blade.boxbeam;
    const std::pair<const char*, const std::vector<double>*> base[4] = {{"baseline_b_s", &b.b_s},
                                                                        {"baseline_h_s", &b.h_s},
                                                                        {"baseline_t_b", &b.t_b},
                                                                        {"baseline_t_h", &b.t_h}};
    for (const auto& [key, v] : base) keys.push_back({"blade.boxbeam", key, {}, *v});
  }
  return keys;
}

// The lines `key = value` added to the end of one table.
struct Insertion {
  std::string table;
  std::vector<std::string> lines;
};

// The edit that adds `ins` to the end of its table in `root` (at the end of the file if absent).
Edit insertion_edit(const std::string& text, const SourceText& src, const toml::table& root,
                    const Insertion& ins) {
  const toml::table* t = table_at(root, ins.table);
  std::string body;
  if (t == nullptr) {
    if (ins.table.find('.') != std::string::npos)
      throw std::invalid_argument(fmt::format("case_with_design: the case text has no [{}]", ins.table));
    body = fmt::format("{}\n[{}]\n", text.empty() || text.back() == '\n' ? "" : "\n", ins.table);
    for (const auto& l : ins.lines) body += l + "\n";
    return {text.size(), text.size(), body};
  }
  // The table's last key/value (not a [sub-table]).
  const toml::key* last_key = nullptr;
  const toml::node* last = nullptr;
  for (auto&& [k, v] : *t) {
    if (v.is_array_of_tables() || (v.is_table() && !v.as_table()->is_inline())) continue;
    const auto& e = v.source().end;
    if (last == nullptr || e.line > last->source().end.line ||
        (e.line == last->source().end.line && e.column > last->source().end.column))
      last = &v, last_key = &k;
  }
  if (t->is_inline()) {  // key = { ... }: after its last value, or inside the braces of {}
    std::size_t at = 0;
    if (last != nullptr) {
      at = src.offset_after(*last);
    } else {
      at = src.offset_after(*t) - 1;
      if (at >= text.size() || text[at] != '}')
        throw std::logic_error(fmt::format("case_with_design: no closing brace of {}", ins.table));
    }
    for (std::size_t i = 0; i < ins.lines.size(); ++i)
      body += (last == nullptr && i == 0 ? " " : ", ") + ins.lines[i];
    return {at, at, body + (last == nullptr ? " " : "")};
  }
  // After the table's last key/value line, with that line's indentation or dotted-key prefix.
  std::string prefix;
  toml::source_index line = 0;
  if (last != nullptr) {
    const std::size_t key_line = src.line_begin(last_key->source().begin.line);
    prefix = text.substr(key_line, src.offset(last_key->source().begin) - key_line);
    line = last->source().end.line;
  } else {  // an empty [table]: after its header
    line = t->source().begin.line;
    const std::size_t b = src.line_begin(line);
    const std::size_t first = text.find_first_not_of(" \t", b);
    if (first == std::string::npos || text[first] != '[')
      throw std::logic_error(fmt::format("case_with_design: no header line of [{}]", ins.table));
  }
  const std::size_t at = src.after_line(line);
  if (at == text.size() && !text.empty() && text.back() != '\n') body.push_back('\n');
  for (const auto& l : ins.lines) body += prefix + l + "\n";
  return {at, at, body};
}

// Checks the edited text (a bug in rotoropt otherwise): it parses, every value but the design keys is
// that of the input, and every design key reads as its new values.
void check_edit(const std::string& input_text, const std::string& edited, const std::string& name,
                const std::vector<DesignKey>& keys, int elements) {
  toml::table in = reader::parse_document(input_text, name), out;
  try {
    out = toml::parse(std::string_view{edited}, std::string_view{name});
  } catch (const toml::parse_error& e) {
    throw std::logic_error(fmt::format("case_with_design: the edited {} does not parse: {} (line {})", name,
                                       e.description(), e.source().begin.line));
  }
  for (const DesignKey& k : keys) {
    const toml::table* t = table_at(out, k.table);
    const toml::node* n = t ? t->get(k.key) : nullptr;
    const std::optional<std::vector<double>> v =
        n ? per_element(*n, elements) : std::optional<std::vector<double>>(k.input);
    if (!v || *v != k.values)
      throw std::logic_error(
          fmt::format("case_with_design: {}.{} in the edited {} is not the design", k.table, k.key, name));
  }
  const bool had_design = in.contains("design");
  for (const DesignKey& k : keys) {
    if (auto* t = out.at_path(k.table).as_table()) t->erase(k.key);
    if (auto* t = in.at_path(k.table).as_table()) t->erase(k.key);
  }
  if (!had_design && out.contains("design") && out["design"].as_table() && out["design"].as_table()->empty())
    out.erase("design");
  if (in != out)
    throw std::logic_error(
        fmt::format("case_with_design: the edit of {} changed a value that is not the design", name));
}

}  // namespace

std::string case_with_design(const std::string& toml_text, const std::string& name, const CaseInput& c,
                             const Eigen::VectorXd& D, const std::string& header) {
  const int n = c.blade.elements;
  if (D.size() != kDesignPerElement * n)
    throw std::invalid_argument(
        fmt::format("case_with_design: design has {} entries, expected {}", D.size(), kDesignPerElement * n));
  if (!D.allFinite()) throw std::invalid_argument("case_with_design: the design has non-finite entries");
  const toml::table root = reader::parse_document(toml_text, name);
  const SourceText src(toml_text);
  const std::vector<DesignKey> keys = design_keys(c, at_bounds(c, D));

  std::vector<Edit> edits;
  std::vector<Insertion> insertions;
  for (const DesignKey& k : keys) {
    const toml::table* t = table_at(root, k.table);
    const toml::node* node = t ? t->get(k.key) : nullptr;
    if (node == nullptr) {
      if (k.values == k.input) continue;  // the default it takes is the design
      auto it = std::find_if(insertions.begin(), insertions.end(),
                             [&](const Insertion& i) { return i.table == k.table; });
      if (it == insertions.end()) it = insertions.insert(insertions.end(), Insertion{k.table, {}});
      it->lines.push_back(fmt::format("{} = {}", k.key, toml_values(k.values)));
      continue;
    }
    const std::optional<std::vector<double>> old = per_element(*node, n);
    if (!old || *old != k.input)
      throw std::invalid_argument(
          fmt::format("case_with_design: {}.{} of {} is not that of the case given", k.table, k.key, name));
    if (const toml::array* a = node->as_array()) {
      for (int e = 0; e < n; ++e) {
        if (k.values[e] == (*old)[e]) continue;
        const toml::node& x = *a->get(static_cast<std::size_t>(e));
        edits.push_back({src.offset(x.source().begin), src.offset_after(x), toml_float(k.values[e])});
      }
    } else if (k.values != *old) {  // one number: stays one if the new design is uniform
      edits.push_back({src.offset(node->source().begin), src.offset_after(*node), toml_values(k.values)});
    }
  }
  for (const Insertion& ins : insertions) edits.push_back(insertion_edit(toml_text, src, root, ins));
  std::string header_lines;
  std::istringstream lines(header);
  for (std::string line; std::getline(lines, line);) header_lines += "# " + line + "\n";
  edits.push_back({src.start(), src.start(), header_lines});
  const std::string edited = apply_edits(toml_text, std::move(edits));
  check_edit(toml_text, edited, name, keys, n);
  return edited;
}

}  // namespace rotoropt::input
