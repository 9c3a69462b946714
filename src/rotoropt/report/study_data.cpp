#include "rotoropt/report/study_data.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <set>
#include <vector>

#include "rotoropt/core/errors.hpp"
#include "rotoropt/report/report_data.hpp"

namespace rotoropt::report {

namespace {

namespace fs = std::filesystem;
using Json = nlohmann::ordered_json;
using T = Json::value_t;

std::string read_text(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in)
    throw InputError(
        fmt::format("{}: cannot read file (not the output of python3 -m rotoropt.study?)", path.string()));
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// The value at `key`: a string, object, list or boolean of that type; number_float any finite number,
// number_unsigned a whole number >= 0. InputError naming the file and key otherwise.
const Json& need(const Json& doc, const std::string& key, T kind, const fs::path& path) {
  const auto it = doc.find(key);
  bool ok = it != doc.end();
  if (ok && kind == T::number_float)
    ok = it->is_number() && std::isfinite(it->get<double>());
  else if (ok && kind == T::number_unsigned)
    ok = it->is_number_integer() && it->get<long long>() >= 0;
  else if (ok)
    ok = it->type() == kind;
  if (!ok) {
    const char* what = kind == T::number_float      ? "a number"
                       : kind == T::number_unsigned ? "a whole number >= 0"
                       : kind == T::string          ? "a string"
                       : kind == T::array           ? "a list"
                       : kind == T::boolean         ? "true or false"
                                                    : "an object";
    throw InputError(fmt::format("{}: {}: {} (expected {})", path.string(), key,
                                 it == doc.end() ? "missing" : "of the wrong type", what));
  }
  return *it;
}

// The rows of a CSV text as Python's csv module writes it: a cell holding a comma, a quote or a line
// break is quoted, its quotes doubled; rows end in "\n" ("\r\n" read too).
std::vector<std::vector<std::string>> parse_csv(const std::string& text, const fs::path& path) {
  std::vector<std::vector<std::string>> rows;
  std::vector<std::string> row;
  std::string cell;
  bool quoted = false, any = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (quoted) {
      if (c != '"') {
        cell += c;
      } else if (i + 1 < text.size() && text[i + 1] == '"') {
        cell += '"', ++i;
      } else {
        quoted = false;
      }
    } else if (c == '"' && cell.empty()) {
      quoted = any = true;
    } else if (c == ',') {
      row.push_back(std::move(cell)), cell.clear(), any = true;
    } else if (c == '\n' || c == '\r') {
      if (c == '\r' && i + 1 < text.size() && text[i + 1] == '\n') ++i;
      row.push_back(std::move(cell)), cell.clear();
      rows.push_back(std::move(row)), row.clear(), any = false;
    } else {
      cell += c, any = true;
    }
  }
  if (quoted) throw InputError(fmt::format("{}: a quoted cell is not closed", path.string()));
  if (any || !cell.empty()) row.push_back(std::move(cell)), rows.push_back(std::move(row));
  return rows;
}

std::vector<std::string> split_names(const std::string& text) {
  std::vector<std::string> names;
  std::size_t from = 0;
  while (!text.empty()) {
    const std::size_t at = text.find("; ", from);
    names.push_back(text.substr(from, at == std::string::npos ? std::string::npos : at - from));
    if (at == std::string::npos) break;
    from = at + 2;
  }
  return names;
}

// results.csv, its header the study.json's columns and one row per unit.
struct Table {
  fs::path path;
  std::string unit;  // "start", "sample": rows are named by it in the messages
  std::vector<std::string> columns;
  std::vector<std::vector<std::string>> rows;
  std::map<std::string, std::size_t> index;

  bool has(const std::string& column) const { return index.count(column) > 0; }
  std::size_t at(const std::string& column) const {
    const auto it = index.find(column);
    if (it == index.end())
      throw InputError(fmt::format("{}: column \"{}\" missing (not the results of a {} study?)",
                                   path.string(), column, unit == "start" ? "multistart" : "montecarlo"));
    return it->second;
  }
  const std::string& text(std::size_t row, const std::string& column) const { return rows[row][at(column)]; }
  std::string where(std::size_t row, const std::string& column) const {
    return fmt::format("{}: {} {}: {}", path.string(), unit, row, column);
  }
  // A finite number, or null for an empty cell.
  Json number(std::size_t row, const std::string& column) const {
    const std::string& s = text(row, column);
    if (s.empty()) return nullptr;
    double v = 0.0;
    const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
    if (ec != std::errc() || end != s.data() + s.size() || !std::isfinite(v))
      throw InputError(fmt::format("{}: \"{}\" is not a finite number", where(row, column), s));
    return v;
  }
  Json whole(std::size_t row, const std::string& column) const {
    const Json v = number(row, column);
    if (!v.is_null() && v.get<double>() != std::floor(v.get<double>()))
      throw InputError(
          fmt::format("{}: \"{}\" is not a whole number", where(row, column), text(row, column)));
    return v.is_null() ? v : Json(static_cast<long long>(v.get<double>()));
  }
  // A number an ok unit must have.
  double required(std::size_t row, const std::string& column) const {
    const Json v = number(row, column);
    if (v.is_null()) throw InputError(fmt::format("{}: empty in an ok {}", where(row, column), unit));
    return v.get<double>();
  }
};

Table read_table(const fs::path& root, const Json& doc, const std::string& unit, const fs::path& json_path) {
  Table t;
  t.path = root / "results.csv";
  t.unit = unit;
  auto rows = parse_csv(read_text(t.path), t.path);
  if (rows.empty()) throw InputError(fmt::format("{}: empty (no header)", t.path.string()));
  t.columns = rows.front();
  rows.erase(rows.begin());
  for (std::size_t j = 0; j < t.columns.size(); ++j)
    if (!t.index.emplace(t.columns[j], j).second)
      throw InputError(fmt::format("{}: column \"{}\" twice", t.path.string(), t.columns[j]));
  const Json& columns = doc["columns"];
  if (columns.size() != t.columns.size() || !std::equal(t.columns.begin(), t.columns.end(), columns.begin(),
                                                        [](const std::string& a, const Json& b) {
                                                          return b.is_string() && a == b.get<std::string>();
                                                        }))
    throw InputError(fmt::format("{}: the header is not study.json's columns ({}: columns)", t.path.string(),
                                 json_path.string()));
  const std::size_t size = doc["size"].get<std::size_t>();
  if (rows.size() != size)
    throw InputError(fmt::format("{}: {} rows, but {} says size {}", t.path.string(), rows.size(),
                                 json_path.string(), size));
  for (std::size_t i = 0; i < rows.size(); ++i)
    if (rows[i].size() != t.columns.size())
      throw InputError(fmt::format("{}: {} {}: {} cells, the header has {}", t.path.string(), unit, i,
                                   rows[i].size(), t.columns.size()));
  t.rows = std::move(rows);
  return t;
}

// study.json: the fields every kind has, checked.
Json read_header(const fs::path& path) {
  Json doc = Json::parse(read_text(path), nullptr, false);
  if (doc.is_discarded() || !doc.is_object())
    throw InputError(fmt::format("{}: not a JSON object", path.string()));
  if (doc.value("format", "") != "rotoropt-study")
    throw InputError(
        fmt::format("{}: format: expected \"rotoropt-study\" (not the output of python3 -m "
                    "rotoropt.study?)",
                    path.string()));
  if (need(doc, "format_version", T::number_unsigned, path) != 1)
    throw InputError(fmt::format("{}: format_version: only 1 is understood", path.string()));
  for (const char* key : {"kind", "study", "case", "unit"}) need(doc, key, T::string, path);
  for (const char* key : {"size", "ok", "failed"}) need(doc, key, T::number_unsigned, path);
  if (doc["ok"].get<long long>() + doc["failed"].get<long long>() != doc["size"].get<long long>())
    throw InputError(fmt::format("{}: ok + failed is not size", path.string()));
  for (const Json& c : need(doc, "columns", T::array, path))
    if (!c.is_string()) throw InputError(fmt::format("{}: columns: not every one a string", path.string()));
  return doc;
}

std::string label_of(const fs::path& root) {
  std::error_code ec;
  std::string label = root.lexically_normal().filename().string();
  if (label.empty() || label == ".")
    label = fs::absolute(root, ec).lexically_normal().parent_path().filename().string();
  return label;
}

// The rows' statuses checked against the known ones and study.json's ok count.
void check_statuses(const Table& t, const Json& doc, const fs::path& json_path,
                    const std::set<std::string>& known) {
  std::size_t ok = 0;
  for (std::size_t i = 0; i < t.rows.size(); ++i) {
    const Json index = t.whole(i, t.unit);
    if (index.is_null() || index.get<long long>() != static_cast<long long>(i))
      throw InputError(fmt::format("{}: row {} is {} {}, not {} {} (one row per {}, in order)",
                                   t.path.string(), i, t.unit, t.text(i, t.unit), t.unit, i, t.unit));
    const std::string& status = t.text(i, "status");
    if (!known.count(status))
      throw InputError(fmt::format("{}: \"{}\" is not a status of the study", t.where(i, "status"), status));
    ok += status == "ok";
  }
  if (ok != doc["ok"].get<std::size_t>())
    throw InputError(fmt::format("{}: {} rows are ok, but {} says ok {}", t.path.string(), ok,
                                 json_path.string(), doc["ok"].get<std::size_t>()));
}

// The constraints of study.json (case.constraints()), checked.
const Json& read_constraints(const Json& doc, const fs::path& path) {
  const Json& constraints = need(doc, "constraints", T::array, path);
  for (const Json& c : constraints) {
    if (!c.is_object())
      throw InputError(fmt::format("{}: constraints: not every one an object", path.string()));
    const std::string p = path.string() + ": constraints";
    for (const char* key : {"name", "function"}) need(c, key, T::string, p);
    need(c, "bound", T::number_float, p), need(c, "scale", T::number_float, p);
    need(c, "upper", T::boolean, p);
  }
  return constraints;
}

bool violates(const Json& c, double f) {  // (upper ? f - bound : bound - f) / scale > 0
  const double bound = c["bound"].get<double>(), scale = c["scale"].get<double>();
  return (c["upper"].get<bool>() ? f - bound : bound - f) / scale > 0.0;
}

Json multistart(const Json& doc, const Table& t, const fs::path& path) {
  check_statuses(t, doc, path, {"ok", "iteration_limit", "infeasible", "no_convergence", "bad_input"});
  const Json& names = need(doc, "variables", T::array, path);
  const Json& lower = need(doc, "lower", T::array, path);
  const Json& upper = need(doc, "upper", T::array, path);
  if (lower.size() != names.size() || upper.size() != names.size())
    throw InputError(fmt::format("{}: variables, lower and upper differ in length", path.string()));
  Json vars = Json::array();
  for (std::size_t k = 0; k < names.size(); ++k) {
    if (!names[k].is_string() || !lower[k].is_number() || !upper[k].is_number())
      throw InputError(
          fmt::format("{}: variables[{}]: a name with a number as each bound", path.string(), k));
    const std::string name = names[k].get<std::string>();
    const auto open = name.find('[');
    const std::string quantity = name.substr(0, open);
    int element = 0;
    if (open == std::string::npos || name.back() != ']' ||
        std::from_chars(name.data() + open + 1, name.data() + name.size() - 1, element).ptr !=
            name.data() + name.size() - 1)
      throw InputError(
          fmt::format("{}: variables: \"{}\" is not of the form quantity[element]", path.string(), name));
    t.at("start:" + name), t.at("optimum:" + name);
    vars.push_back({{"name", name},
                    {"quantity", quantity},
                    {"unit", design_unit(quantity)},
                    {"element", element},
                    {"lower", lower[k]},
                    {"upper", upper[k]}});
  }
  Json out;
  out["variables"] = vars;
  out["constraints"] = read_constraints(doc, path);
  out["J0"] = need(doc, "J0", T::number_float, path);
  out["rows"] = Json::array();
  for (std::size_t i = 0; i < t.rows.size(); ++i) {
    const bool ok = t.text(i, "status") == "ok";
    Json row = {{"start", i}, {"status", t.text(i, "status")}, {"message", t.text(i, "message")}};
    row["exit_status"] = t.whole(i, "exit_status");
    const std::string& feasible = t.text(i, "feasible");
    if (feasible != "true" && feasible != "false" && !(feasible.empty() && !ok))
      throw InputError(fmt::format("{}: \"{}\" is not true or false", t.where(i, "feasible"), feasible));
    row["feasible"] = feasible.empty() ? Json(nullptr) : Json(feasible == "true");
    for (const char* key : {"iterations", "analyses"}) row[key] = t.whole(i, key);
    for (const char* key : {"max_violation", "J_start", "J", "J_over_J0"}) row[key] = t.number(i, key);
    if (ok) t.required(i, "J"), t.required(i, "J_over_J0");
    if (row["feasible"] == true && row["J"].is_null())
      throw InputError(fmt::format("{}: empty in a feasible {}", t.where(i, "J"), t.unit));
    row["active"] = split_names(t.text(i, "active"));
    Json start = Json::object(), optimum = Json::object();
    for (const Json& v : vars) {
      start[v["name"].get<std::string>()] = t.number(i, "start:" + v["name"].get<std::string>());
      optimum[v["name"].get<std::string>()] = t.number(i, "optimum:" + v["name"].get<std::string>());
    }
    row["start_design"] = start, row["optimum_design"] = optimum;
    out["rows"].push_back(row);
  }

  // The best: the feasible start of the lowest J (its J that of its row), or null if none is feasible.
  const auto best_it = doc.find("best");
  if (best_it == doc.end())
    throw InputError(fmt::format("{}: best: missing (null if no start is feasible)", path.string()));
  const Json& rows = out["rows"];
  const auto feasible_ok = [](const Json& r) { return r["feasible"] == true && r["status"] == "ok"; };
  if (best_it->is_null()) {
    if (std::any_of(rows.begin(), rows.end(), feasible_ok))
      throw InputError(fmt::format("{}: best: null, but results.csv has a feasible start", path.string()));
    out["best"] = nullptr;
    return out;
  }
  if (!best_it->is_object()) throw InputError(fmt::format("{}: best: an object or null", path.string()));
  const Json& best = *best_it;
  const std::string p = path.string() + ": best";
  const auto start = need(best, "start", T::number_unsigned, p).get<std::size_t>();
  const double J = need(best, "J", T::number_float, p).get<double>();
  need(best, "J_over_J0", T::number_float, p), need(best, "rechecked", T::boolean, p);
  for (const Json& v : need(best, "violations", T::array, p))
    if (!v.is_string()) throw InputError(fmt::format("{}: violations: not every one a name", p));
  if (start >= rows.size() || rows[start]["feasible"] != true)
    throw InputError(fmt::format("{}: start {} is not a feasible start of results.csv", p, start));
  const auto near = [](double a, double b) {
    return std::abs(a - b) <= 1e-9 * std::max(std::abs(a), std::abs(b));
  };
  if (!near(J, rows[start]["J"].get<double>()))
    throw InputError(fmt::format("{}: J {} is not start {}'s J in results.csv", p, J, start));
  for (const Json& r : rows)
    if (feasible_ok(r) && r["J"].get<double>() < J && !near(J, r["J"].get<double>()))
      throw InputError(
          fmt::format("{}: start {} has J {}, but start {} of results.csv is feasible with a lower J", p,
                      start, J, r["start"].get<std::size_t>()));
  out["best"] = best;
  return out;
}

Json montecarlo(const Json& doc, const Table& t, const fs::path& path) {
  check_statuses(t, doc, path, {"ok", "no_convergence", "bad_input"});
  const Json& constraints = read_constraints(doc, path);
  const Json& fractions = need(doc, "fractions", T::object, path);
  Json out;
  out["constraints"] = constraints;
  for (const char* key : {"scatter", "nominal"})
    if (doc.contains(key)) out[key] = need(doc, key, T::object, path);
  // Every alpha_ column and every constrained function, by sample.
  std::vector<std::string> functions;
  for (const std::string& c : t.columns)
    if (c.rfind("alpha_", 0) == 0) functions.push_back(c);
  for (const Json& c : constraints) {
    const std::string f = c["function"].get<std::string>();
    t.at(f);
    if (std::find(functions.begin(), functions.end(), f) == functions.end()) functions.push_back(f);
  }
  std::vector<std::size_t> violating(constraints.size(), 0);
  std::size_t any = 0, ok_count = 0;
  out["rows"] = Json::array();
  for (std::size_t i = 0; i < t.rows.size(); ++i) {
    const bool ok = t.text(i, "status") == "ok";
    Json row = {{"sample", i}, {"status", t.text(i, "status")}, {"message", t.text(i, "message")}};
    row["exit_status"] = t.whole(i, "exit_status");
    row["J"] = t.number(i, "J");
    Json values = Json::object();
    for (const std::string& f : functions) values[f] = t.number(i, f);
    row["functions"] = values;
    const std::vector<std::string> said = split_names(t.text(i, "violated"));
    row["violated"] = said;
    if (ok) {
      t.required(i, "J");
      ++ok_count;
      std::vector<std::string> found;
      for (std::size_t k = 0; k < constraints.size(); ++k)
        if (violates(constraints[k], t.required(i, constraints[k]["function"].get<std::string>())))
          ++violating[k], found.push_back(constraints[k]["name"].get<std::string>());
      any += !found.empty();
      if (std::set<std::string>(said.begin(), said.end()) !=
          std::set<std::string>(found.begin(), found.end()))
        throw InputError(fmt::format("{}: \"{}\", but by its functions the sample violates \"{}\"",
                                     t.where(i, "violated"), t.text(i, "violated"), fmt::join(found, "; ")));
    }
    out["rows"].push_back(row);
  }
  // The fractions of the ok samples violating each constraint, recomputed and checked against study.json.
  const auto check = [&](const std::string& key, const Json& given, std::size_t count) {
    const double share = ok_count ? static_cast<double>(count) / static_cast<double>(ok_count) : 0.0;
    const bool same =
        given.is_number() ? std::abs(given.get<double>() - share) <= 1e-12 : given.is_null() && ok_count == 0;
    if (!same)
      throw InputError(fmt::format("{}: {}: {}, but {} of the {} ok samples of results.csv violate it ({})",
                                   path.string(), key, given.dump(), count, ok_count, share));
    return Json{{"fraction", share}, {"count", count}};
  };
  out["fractions"] = Json::array();
  for (std::size_t k = 0; k < constraints.size(); ++k) {
    const std::string name = constraints[k]["name"].get<std::string>();
    if (!fractions.contains(name))
      throw InputError(
          fmt::format("{}: fractions: \"{}\" missing (a constraint of the study)", path.string(), name));
    Json f = check("fractions: " + name, fractions[name], violating[k]);
    f["name"] = name;
    out["fractions"].push_back(f);
  }
  if (fractions.size() != constraints.size())
    throw InputError(fmt::format("{}: fractions: a name that is none of the constraints", path.string()));
  if (!doc.contains("violating_any"))
    throw InputError(fmt::format("{}: violating_any: missing", path.string()));
  out["violating_any"] = check("violating_any", doc["violating_any"], any);
  return out;
}

}  // namespace

bool is_study(const std::string& dir) {
  std::error_code ec;
  const fs::path root(dir);
  return fs::is_regular_file(root / "study.json", ec) && !fs::exists(root / "sweep.json", ec) &&
         !fs::exists(root / "history.json", ec);
}

Json sweep_study(const std::string& dir, const Json& points) {
  const fs::path path = fs::path(dir) / "study.json";
  std::error_code ec;
  if (!fs::exists(path, ec)) return nullptr;
  const Json doc = read_header(path);
  if (doc["kind"] != "sweep")
    throw InputError(fmt::format("{}: kind: \"{}\" beside a sweep.json (expected \"sweep\")", path.string(),
                                 doc["kind"].get<std::string>()));
  const std::size_t ok = static_cast<std::size_t>(std::count_if(
      points.begin(), points.end(), [](const Json& p) { return p.value("status", "") == "ok"; }));
  if (doc["size"] != points.size() || doc["ok"] != ok)
    throw InputError(fmt::format("{}: size {}, ok {}, but sweep.json has {} points, {} ok", path.string(),
                                 doc["size"].dump(), doc["ok"].dump(), points.size(), ok));
  Json s;
  for (const char* key : {"kind", "study", "unit", "size", "ok", "failed"}) s[key] = doc[key];
  return s;
}

Json study_data(const std::string& dir) {
  const fs::path root(dir), path = root / "study.json";
  const Json doc = read_header(path);
  const std::string kind = doc["kind"].get<std::string>();
  if (kind == "sweep")
    throw InputError(
        fmt::format("{}: kind \"sweep\", but {} is missing", path.string(), (root / "sweep.json").string()));
  if (kind != "multistart" && kind != "montecarlo")
    throw InputError(fmt::format("{}: kind: \"{}\" is not a kind of study (sweep, multistart, montecarlo)",
                                 path.string(), kind));
  const Table table = read_table(root, doc, kind == "multistart" ? "start" : "sample", path);
  for (const char* column : {"status", "exit_status", "message", "J"}) table.at(column);
  Json study = {{"label", label_of(root)}, {"dir", dir}};
  for (const char* key : {"kind", "study", "case", "unit", "size", "ok", "failed"}) study[key] = doc[key];
  if (doc.contains("seed") && doc["seed"].is_number_integer()) study["seed"] = doc["seed"];
  study.update(kind == "multistart" ? multistart(doc, table, path) : montecarlo(doc, table, path));
  return study;
}

}  // namespace rotoropt::report
