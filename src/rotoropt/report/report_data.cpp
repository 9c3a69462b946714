#include "rotoropt/report/report_data.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "rotoropt/core/errors.hpp"
#include "rotoropt/recorder/recorder.hpp"
#include "rotoropt/report/study_data.hpp"

namespace rotoropt::report {

namespace {

namespace fs = std::filesystem;
using Json = nlohmann::ordered_json;

Json read_json(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in)
    throw InputError(
        fmt::format("{}: cannot read file (not the output of rotoropt optimize?)", path.string()));
  const std::string text{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  Json j = Json::parse(text, nullptr, false);
  if (j.is_discarded() || !j.is_object())
    throw InputError(fmt::format("{}: not a JSON object", path.string()));
  return j;
}

// The value at `key` of history.json, of the given kind; InputError naming the file and key otherwise.
const Json& field(const Json& h, const char* key, Json::value_t kind, const fs::path& file) {
  const auto it = h.find(key);
  const bool number_ok = kind == Json::value_t::number_float && it != h.end() && it->is_number();
  if (it == h.end() || (!number_ok && it->type() != kind))
    throw InputError(
        fmt::format("{}: {}: missing or of the wrong type (a history.json of rotoropt optimize "
                    "from before the report existed? run the optimization again)",
                    file.string(), key));
  return *it;
}

// "t_h[3]" → ("t_h", 3).
std::pair<std::string, int> split_name(const std::string& name, const fs::path& file) {
  const auto open = name.find('['), close = name.find(']');
  if (open == std::string::npos || close != name.size() - 1 || close <= open + 1)
    throw InputError(fmt::format("{}: design_variables: \"{}\" is not of the form quantity[element]",
                                 file.string(), name));
  int element = 0;
  try {
    element = std::stoi(name.substr(open + 1, close - open - 1));
  } catch (const std::exception&) {
    throw InputError(fmt::format("{}: design_variables: \"{}\" has no element number", file.string(), name));
  }
  return {name.substr(0, open), element};
}

}  // namespace

std::string design_unit(const std::string& quantity) {
  if (quantity == "m_ns") return "m0";
  if (quantity == "y_ns" || quantity == "y0") return "c";
  if (quantity == "b_s" || quantity == "h_s" || quantity == "t_b" || quantity == "t_h") return "in";
  return "-";  // the generic blade's stiffness scale factors
}

Json run_data(const std::string& dir) {
  const fs::path root(dir);
  std::error_code ec;
  if (!fs::is_directory(root, ec))
    throw InputError(fmt::format("{}: not a directory (the --out of rotoropt optimize)", dir));
  const fs::path history_path = root / "history.json";
  const Json h = read_json(history_path);
  const recorder::RecordedRun rec = recorder::read_recorder((root / "recorder.sqlite").string());

  using T = Json::value_t;
  Json run;
  std::string label = fs::path(dir).lexically_normal().filename().string();
  if (label.empty() || label == ".")
    label = fs::absolute(root, ec).lexically_normal().parent_path().filename().string();
  run["label"] = label;
  run["dir"] = dir;
  for (const char* key : {"case", "optimizer", "sensitivity", "status", "message", "section"})
    run[key] = field(h, key, T::string, history_path);
  run["termination"] = field(h, "termination", T::object, history_path);
  run["elements"] = field(h, "elements", T::array, history_path);

  const Json& names = field(h, "design_variables", T::array, history_path);
  const Json& lower = field(h, "lower", T::array, history_path);
  const Json& upper = field(h, "upper", T::array, history_path);
  const Json& x0 = field(h, "x0", T::array, history_path);
  const Json& x = field(h, "x", T::array, history_path);
  if (lower.size() != names.size() || upper.size() != names.size() || x0.size() != names.size() ||
      x.size() != names.size())
    throw InputError(
        fmt::format("{}: design_variables, lower, upper, x0 and x differ in length", history_path.string()));
  Json vars = Json::array();
  for (std::size_t i = 0; i < names.size(); ++i) {
    const auto [quantity, element] = split_name(names[i].get<std::string>(), history_path);
    vars.push_back({{"name", names[i]},
                    {"quantity", quantity},
                    {"unit", design_unit(quantity)},
                    {"element", element},
                    {"lower", lower[i]},
                    {"upper", upper[i]},
                    {"initial", x0[i]},
                    {"optimum", x[i]}});
  }
  run["design_variables"] = vars;
  run["constraints"] = field(h, "constraints", T::array, history_path);
  for (const char* key : {"initial", "optimum", "hub_loads_4p_initial", "hub_loads_4p_optimum"})
    run[key] = field(h, key, T::object, history_path);
  run["objective_change_percent"] = field(h, "objective_change_percent", T::number_float, history_path);
  run["counts"] = field(h, "counts", T::object, history_path);
  run["timing_s"] = field(h, "timing_s", T::object, history_path);

  // The reported point (absent from a history.json of before it existed).
  if (const auto kept = h.find("kept"); kept != h.end() && kept->is_object()) run["kept"] = *kept;
  // Several flight conditions: the objective's form and each condition's J and hub loads; every run
  // since the multi-point optimization: the roots unstable at the optimum (docs/optimization.md).
  for (const auto& [key, kind] : {std::pair{"objective_form", T::string}, std::pair{"conditions", T::array},
                                  std::pair{"unstable_roots", T::array}})
    if (h.contains(key)) run[key] = field(h, key, kind, history_path);

  // Per iteration, the wall time of the records written since the previous one, split into the
  // analysis and the sensitivity stages (the recorder's timing_s of each record). An iteration record
  // counts the analyses so far (docs/optimization.md, "Counts"): its records run up to the one before
  // the next analysis, so that the sensitivity about its last analysis is its own.
  Json iterations = field(h, "iterations", T::array, history_path);
  if (rec.iterations.size() != iterations.size())
    throw InputError(fmt::format("{}: {} iterations, but the recorder holds {} (not the same run?)",
                                 history_path.string(), iterations.size(), rec.iterations.size()));
  auto is_analysis = [](const recorder::AnalysisRecord& r) {
    return std::any_of(r.timing_s.begin(), r.timing_s.end(),
                       [](const auto& t) { return t.first == "analysis"; });
  };
  std::size_t next = 0;
  int analyses_so_far = 0;
  for (std::size_t k = 0; k < iterations.size(); ++k) {
    const int until = rec.iterations[k].analyses;
    double analysis_s = 0.0, sensitivity_s = 0.0;
    int count = 0;
    for (; next < rec.analyses.size(); ++next) {
      const recorder::AnalysisRecord& a = rec.analyses[next];
      if (is_analysis(a)) {
        if (analyses_so_far >= until) break;
        ++analyses_so_far, ++count;
      }
      for (const auto& [stage, seconds] : a.timing_s) {
        if (stage == "analysis") analysis_s += seconds;
        if (stage == "sensitivity") sensitivity_s += seconds;
      }
    }
    iterations[k]["analyses"] = count;
    iterations[k]["analysis_s"] = analysis_s;
    iterations[k]["sensitivity_s"] = sensitivity_s;
  }
  run["iterations"] = iterations;
  return run;
}

bool is_sweep(const std::string& dir) {
  std::error_code ec;
  return fs::is_regular_file(fs::path(dir) / "sweep.json", ec) &&
         !fs::exists(fs::path(dir) / "history.json", ec);
}

Json sweep_data(const std::string& dir) {
  const fs::path root(dir);
  const fs::path path = root / "sweep.json";
  const Json s = read_json(path);
  using T = Json::value_t;
  if (s.value("format", "") != "rotoropt-sweep")
    throw InputError(fmt::format(
        "{}: format: expected \"rotoropt-sweep\" (not the output of rotoropt sweep?)", path.string()));
  const auto need = [&](const char* key, T kind) -> const Json& {
    const auto it = s.find(key);
    if (it == s.end() || it->type() != kind)
      throw InputError(fmt::format("{}: {}: missing or of the wrong type", path.string(), key));
    return *it;
  };
  Json sweep;
  std::error_code ec;
  std::string label = root.lexically_normal().filename().string();
  if (label.empty() || label == ".")
    label = fs::absolute(root, ec).lexically_normal().parent_path().filename().string();
  sweep["label"] = label;
  sweep["dir"] = dir;
  sweep["case"] = need("case", T::string);
  sweep["program"] = s.value("program", "");
  sweep["condition"] = s.contains("condition") && s["condition"].is_string() ? s["condition"] : Json("");
  sweep["parameters"] = need("parameters", T::array);
  sweep["columns"] = need("columns", T::array);
  sweep["points"] = need("points", T::array);
  if (sweep["parameters"].empty())
    throw InputError(fmt::format("{}: parameters: empty (a sweep has at least one)", path.string()));
  // A sweep study of python3 -m rotoropt.study (its study.json beside sweep.json): said on the page.
  if (Json study = sweep_study(dir, sweep["points"]); !study.is_null()) sweep["study"] = std::move(study);
  return sweep;
}

Json report_data(const std::vector<std::string>& dirs) {
  Json j;
  j["format"] = "rotoropt-report-data";
  j["version"] = 1;
  // A multi-start or Monte Carlo study (study.json, no sweep.json): one at a time, drawn as its kind.
  if (const auto study = std::find_if(dirs.begin(), dirs.end(), is_study); study != dirs.end()) {
    if (dirs.size() != 1)
      throw InputError(fmt::format("report: {} is a study (study.json): report one study at a time", *study));
    j["study"] = study_data(*study);
    j["kind"] = j["study"]["kind"];
    return j;
  }
  // Sweeps (sweep.json and no history.json) and optimization runs are drawn differently: not together.
  const auto sweep = std::find_if(dirs.begin(), dirs.end(), is_sweep);
  const auto run = std::find_if_not(dirs.begin(), dirs.end(), is_sweep);
  if (sweep != dirs.end() && run != dirs.end())
    throw InputError(
        fmt::format("report: {} is a sweep (sweep.json) and {} is not: report sweeps and "
                    "optimization runs separately",
                    *sweep, *run));
  if (sweep != dirs.end()) {
    j["kind"] = "sweep";
    j["sweeps"] = Json::array();
    for (const std::string& d : dirs) j["sweeps"].push_back(sweep_data(d));
    return j;
  }
  j["runs"] = Json::array();
  for (const std::string& d : dirs) j["runs"].push_back(run_data(d));
  return j;
}

}  // namespace rotoropt::report
