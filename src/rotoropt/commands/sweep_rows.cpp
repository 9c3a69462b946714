// The points and rows of `rotoropt sweep` (docs/sweep.md): the checks, one point's analysis, the table.
#include "rotoropt/commands/sweep_rows.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <numbers>
#include <stdexcept>

#include "rotoropt/aero/airloads.hpp"
#include "rotoropt/commands/commands.hpp"
#include "rotoropt/core/errors.hpp"
#include "rotoropt/input/plausibility.hpp"
#include "rotoropt/input/remesh.hpp"
#include "rotoropt/input/toml_reader.hpp"
#include "rotoropt/pipeline/analysis.hpp"
#include "rotoropt/response/trim_limits.hpp"

namespace rotoropt::commands::sweep_rows {

namespace {

using Json = nlohmann::ordered_json;
using sweep_grid::CaseDocument;
using sweep_grid::Parameter;

constexpr double kRad = 180.0 / std::numbers::pi;
constexpr const char* kHub[6] = {"Fx4", "Fy4", "Fz4", "Mx4", "My4", "Mz4"};
constexpr const char* kTrim[7] = {"theta0_deg",       "theta1c_deg",  "theta1s_deg",  "shaft_tilt_deg",
                                  "lateral_tilt_deg", "inflow_ratio", "advance_ratio"};

// A case message with its ":<line>" dropped: the lines are those of the edited document, not of the
// case file.
std::string without_line(const std::string& message, const std::string& path) {
  const std::string prefix = path + ":";
  if (message.rfind(prefix, 0) != 0) return message;
  std::size_t k = prefix.size();
  while (k < message.size() && message[k] >= '0' && message[k] <= '9') ++k;
  if (k == prefix.size() || k >= message.size() || message[k] != ':') return message;
  return path + message.substr(k);
}

// The case of one point: the base document with the point's values set, read as a case file.
input::CaseInput point_case(const Sweep& s, const std::vector<double>& values) {
  CaseDocument doc = s.document;
  for (std::size_t k = 0; k < s.parameters.size(); ++k) doc.set(s.parameters[k].key, values[k]);
  input::CaseInput c = input::parse_case(doc.text(), s.path);
  if (s.elements) c = input::with_elements(c, *s.elements);
  return c;
}

// A number of sweep.csv: full round-trip precision (messages print the shortest form, fmt's "{}").
std::string number(double v) {
  return fmt::format("{:.17g}", v);
}

std::string csv_cell(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

// The labels of every root over all points, in order of appearance.
std::vector<std::string> root_labels(const std::vector<PointResult>& results,
                                     std::vector<Root> PointResult::*roots) {
  std::vector<std::string> labels;
  for (const PointResult& p : results)
    for (const Root& r : p.*roots)
      if (std::find(labels.begin(), labels.end(), r.label) == labels.end()) labels.push_back(r.label);
  return labels;
}

}  // namespace

const char* status_name(Status s) {
  return s == Status::ok ? "ok" : s == Status::no_convergence ? "no_convergence" : "bad_input";
}
int exit_status(Status s) {
  return s == Status::ok ? 0 : s == Status::no_convergence ? 3 : 2;
}
Status parse_status(const std::string& name) {
  for (const Status s : {Status::ok, Status::no_convergence, Status::bad_input})
    if (name == status_name(s)) return s;
  throw std::invalid_argument("unknown sweep point status " + name);
}

Sweep prepare(const std::string& case_path, const std::string& case_text,
              const std::vector<std::string>& parameter_texts, const std::string& condition,
              std::optional<int> elements) {
  if (parameter_texts.empty())
    throw InputError("--parameter: give at least one, KEY=START:STOP:STEP or KEY=v1,v2,...");
  std::vector<Parameter> parameters;
  for (const std::string& text : parameter_texts) parameters.push_back(sweep_grid::parse_parameter(text));
  const std::size_t n_points = sweep_grid::grid_size(parameters);

  Sweep s{case_path, CaseDocument(case_text, case_path), elements, std::move(parameters), n_points, {}};
  const std::vector<std::string> conditions = s.document.condition_names();
  std::string known;
  for (const std::string& n : conditions) known += fmt::format("{}{}", known.empty() ? "" : ", ", n);
  if (!conditions.empty() && condition.empty())
    throw InputError(
        fmt::format("{}: flight_conditions: a sweep analyses one flight condition: choose it with "
                    "--condition (one of {})",
                    case_path, known));
  if (!condition.empty()) {
    if (conditions.empty())
      throw InputError(fmt::format("--condition {}: {} has no [[flight_conditions]]", condition, case_path));
    s.document.merge_condition(condition);
  } else {
    input::parse_case(case_text, case_path);  // the case file's own problems, with their lines
  }
  {
    input::CaseInput c = input::parse_case(s.document.text(), case_path);
    if (elements) c = input::with_elements(c, *elements);
    if (!c.flight || !c.trim || !c.aero)
      throw InputError(
          fmt::format("{}: a sweep analyses the trimmed response: [aero], [flight] and [trim] "
                      "are needed",
                      case_path));
    s.notice = input::plausibility_notice(c);
  }
  // Each value on its own must be one the case reader takes: a value outside its key's range is a typo
  // that should cost nothing, so it refuses the sweep here (a combination refused is a bad_input row).
  for (const Parameter& p : s.parameters) {
    for (const double v : p.values) {
      const auto fail = [&](const std::string& problem) {
        return InputError(input::reader::one_line(fmt::format("--parameter {}={}: {}", p.key, v, problem)));
      };
      CaseDocument doc = s.document;
      try {
        doc.set(p.key, v);
      } catch (const InputError& e) {
        throw fail(e.what());
      }
      try {
        input::CaseInput c = input::parse_case(doc.text(), case_path);
        if (elements) input::with_elements(c, *elements);
      } catch (const InputError& e) {
        throw fail(without_line(e.what(), case_path));
      }
    }
  }
  return s;
}

std::vector<double> point_values(const Sweep& s, std::size_t index) {
  return sweep_grid::grid_point(s.parameters, index);
}

PointResult analyse_point(const Sweep& s, std::size_t index) {
  PointResult p;
  try {
    const input::CaseInput c = point_case(s, point_values(s, index));
    // The analysis of `rotoropt analyze` (commands::analyze): response, hub loads, stability.
    const pipeline::Analysis a =
        pipeline::run(modes_capped_to_mesh(c), design_of(c, nullptr), {true, true, false});
    const response::PeriodicResponse& r = *a.response;
    const hubloads::HubLoads& h = *a.hub;
    p.objective = h.objective;
    for (int k = 0; k < 6; ++k) p.hub[static_cast<std::size_t>(k)] = h.amplitude_Nb[k];
    // The hub-plane advance ratio of the point (as analyze reports it): the case's μ, or V cos α_s of
    // the trim at a free-stream speed.
    const double mu = aero::hub_plane_mu(a.blade->aero, r.trim.alpha_s);
    p.trim = {r.trim.theta0 * kRad,
              r.trim.theta1c * kRad,
              r.trim.theta1s * kRad,
              r.trim.alpha_s * kRad,
              r.trim.phi_s * kRad,
              r.trim.lambda,
              mu};
    if (a.stability)
      for (const auto& root : a.stability->roots) p.roots.push_back({root.label, root.real, root.imag});
    if (a.multiblade)
      for (const auto& root : a.multiblade->roots)
        p.multiblade.push_back(
            {sweep_grid::multiblade_column(root.label, root.multiblade, root.harmonic, a.multiblade->blades),
             root.real, root.imag});
    if (const auto w = response::stall_warning(r, response::make_vehicle_model(c), mu)) p.message = *w;
  } catch (const InputError& e) {
    p = PointResult{};
    p.status = Status::bad_input;
    p.message = input::reader::one_line(without_line(e.what(), s.path));
  } catch (const ConvergenceError& e) {
    p = PointResult{};
    p.status = Status::no_convergence;
    p.message = input::reader::one_line(e.what());
  }
  return p;
}

Table table(const Sweep& s, const std::vector<PointResult>& results) {
  if (results.size() != s.n_points)
    throw std::logic_error(
        fmt::format("sweep: {} results for a grid of {} points", results.size(), s.n_points));
  const std::vector<Parameter>& parameters = s.parameters;
  Table t;
  // The columns: the parameters, status, exit_status, message, then the numbers.
  // The blade-frame roots, then (with a multiblade stage) the multiblade ones.
  const std::vector<std::string> labels = root_labels(results, &PointResult::roots);
  const std::vector<std::string> multiblade_labels = root_labels(results, &PointResult::multiblade);
  for (const std::string& l : multiblade_labels)
    if (std::find(labels.begin(), labels.end(), l) != labels.end())
      throw std::logic_error("sweep: the multiblade root " + l + " has a blade-frame root's column");
  std::vector<std::string>& columns = t.columns;
  for (const Parameter& p : parameters) columns.push_back(p.key);
  for (const char* c : {"status", "exit_status", "message", "J"}) columns.emplace_back(c);
  for (const char* c : kHub) columns.emplace_back(c);
  for (const char* c : kTrim) columns.emplace_back(c);
  for (const auto* group : {&labels, &multiblade_labels})
    for (const std::string& l : *group) {
      columns.push_back("alpha_" + l);
      columns.push_back("omega_stab_" + l);
    }
  const auto numbers_of = [&](const PointResult& p) {
    std::vector<std::optional<double>> out;
    const bool ok = p.status == Status::ok;
    out.push_back(ok ? std::optional(p.objective) : std::nullopt);
    for (double v : p.hub) out.push_back(ok ? std::optional(v) : std::nullopt);
    for (double v : p.trim) out.push_back(ok ? std::optional(v) : std::nullopt);
    const auto push_roots = [&](const std::vector<std::string>& group, const std::vector<Root>& roots) {
      for (const std::string& l : group) {
        const auto root =
            std::find_if(roots.begin(), roots.end(), [&](const Root& r) { return r.label == l; });
        const bool has = ok && root != roots.end();
        out.push_back(has ? std::optional(root->alpha) : std::nullopt);
        out.push_back(has ? std::optional(root->omega) : std::nullopt);
      }
    };
    push_roots(labels, p.roots);
    push_roots(multiblade_labels, p.multiblade);
    return out;
  };

  std::string& csv = t.csv;
  for (std::size_t k = 0; k < columns.size(); ++k) {
    if (k > 0) csv += ',';
    csv += csv_cell(columns[k]);
  }
  csv += "\n";
  t.points = Json::array();
  for (std::size_t i = 0; i < s.n_points; ++i) {
    const PointResult& p = results[i];
    const std::vector<double> values = point_values(s, i);
    Json j;
    std::string line, where;
    for (std::size_t k = 0; k < parameters.size(); ++k) {
      line += number(values[k]) + ",";
      j[parameters[k].key] = values[k];
      where += fmt::format("{}{} = {}", k ? ", " : "", parameters[k].key, values[k]);
    }
    line += fmt::format("{},{},{}", status_name(p.status), exit_status(p.status), csv_cell(p.message));
    j["status"] = status_name(p.status);
    j["exit_status"] = exit_status(p.status);
    j["message"] = p.message;
    const auto cells = numbers_of(p);
    for (std::size_t k = 0; k < cells.size(); ++k) {
      line += ',';
      if (cells[k]) line += number(*cells[k]);
      j[columns[parameters.size() + 3 + k]] = cells[k] ? Json(*cells[k]) : Json(nullptr);
    }
    csv += line + "\n";
    t.points.push_back(std::move(j));
    if (p.status == Status::ok) {
      ++t.n_ok;
    } else {
      t.failures += fmt::format("  point {} ({}): {}: {}\n", i, where, status_name(p.status), p.message);
    }
  }
  return t;
}

nlohmann::ordered_json document(const Sweep& s, Table& t, const std::string& program,
                                const std::string& case_path, const std::string& condition) {
  nlohmann::ordered_json doc;
  doc["format"] = "rotoropt-sweep";
  doc["format_version"] = 1;
  doc["program"] = program;
  doc["case"] = case_path;
  doc["condition"] = condition.empty() ? nlohmann::ordered_json(nullptr) : nlohmann::ordered_json(condition);
  doc["elements"] = s.elements ? nlohmann::ordered_json(*s.elements) : nlohmann::ordered_json(nullptr);
  doc["parameters"] = nlohmann::ordered_json::array();
  for (const sweep_grid::Parameter& p : s.parameters)
    doc["parameters"].push_back({{"key", p.key}, {"values", p.values}});
  doc["columns"] = t.columns;
  doc["points"] = std::move(t.points);
  return doc;
}

}  // namespace rotoropt::commands::sweep_rows
