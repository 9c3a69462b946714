// rotoropt._core, the compiled core of the Python package `rotoropt` (python/rotoropt/__init__.py
// re-exports it whole): a thin layer over the library's commands, for design studies.
//   case = rotoropt.Case.load("cases/boxbeam-case3.toml")
//   case.design, case.names, case.lower, case.upper        (the free design variables)
//   case.modes(x), case.analyze(x), case.sensitivity(x, method="direct", functions=[...])
//   rotoropt.optimize(case, out="DIR")
// Each call returns a dict with the keys of the CLI's JSON, with numpy arrays where the JSON has lists
// of numbers. Errors arrive as rotoropt.InputError (a ValueError; the CLI's exit 2) or
// rotoropt.ConvergenceError (a RuntimeError; exit 3), with the CLI's message. The GIL is released
// while the library works, so threads can analyse several designs at once. docs/python.md.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <Eigen/Core>
#include <algorithm>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "rotoropt/commands/commands.hpp"
#include "rotoropt/commands/sweep_rows.hpp"
#include "rotoropt/core/errors.hpp"
#include "rotoropt/core/output.hpp"
#include "rotoropt/input/case_input.hpp"
#include "rotoropt/input/toml_reader.hpp"
#include "rotoropt/optimize/nlp.hpp"
#include "rotoropt/optimize/rotor_optimization.hpp"
#include "rotoropt/pipeline/analysis.hpp"
#include "rotoropt/section/design.hpp"
#include "rotoropt/section/design_space.hpp"

namespace py = pybind11;
using Json = nlohmann::ordered_json;

namespace {

// JSON → Python: objects to dicts, arrays of numbers to float64 numpy arrays, other arrays to lists.
py::object to_python(const Json& j) {
  switch (j.type()) {
    case Json::value_t::object: {
      py::dict d;
      for (const auto& [k, v] : j.items()) d[py::str(k)] = to_python(v);
      return d;
    }
    case Json::value_t::array: {
      const bool numbers = !j.empty() && std::all_of(j.begin(), j.end(), [](const Json& e) {
        return e.is_number() && !e.is_boolean();
      });
      if (numbers) {
        py::array_t<double> a(static_cast<py::ssize_t>(j.size()));
        auto m = a.mutable_unchecked<1>();
        for (std::size_t i = 0; i < j.size(); ++i) m(static_cast<py::ssize_t>(i)) = j[i].get<double>();
        return a;
      }
      py::list l;
      for (const auto& e : j) l.append(to_python(e));
      return l;
    }
    case Json::value_t::string:
      return py::str(j.get<std::string>());
    case Json::value_t::boolean:
      return py::bool_(j.get<bool>());
    case Json::value_t::number_integer:
    case Json::value_t::number_unsigned:
      return py::int_(j.get<long long>());
    case Json::value_t::number_float:
      return py::float_(j.get<double>());
    default:
      return py::none();
  }
}

py::array_t<double> to_numpy(const Eigen::VectorXd& v) {
  py::array_t<double> a(v.size());
  auto m = a.mutable_unchecked<1>();
  for (Eigen::Index i = 0; i < v.size(); ++i) m(i) = v[i];
  return a;
}

// A design given from Python: any 1-D sequence of numbers (converted by numpy), or None.
std::optional<Eigen::VectorXd> design_from(const py::object& design) {
  if (design.is_none()) return std::nullopt;
  py::array_t<double, py::array::c_style | py::array::forcecast> a;
  try {
    a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(design);
  } catch (const py::error_already_set&) {
  }
  if (!a || a.ndim() != 1)
    throw rotoropt::InputError("design: expected a one-dimensional sequence of numbers");
  Eigen::VectorXd x(a.shape(0));
  for (py::ssize_t i = 0; i < a.shape(0); ++i) x[i] = a.at(i);
  return x;
}

// A case file, loaded and checked once, with its free design variables.
class Case {
 public:
  // text: the case file's text (None: read from `path`), so that a case travels to a worker as text.
  static Case load(const std::string& path, const std::optional<std::string>& text) {
    Case c;
    {
      py::gil_scoped_release release;
      constexpr std::uintmax_t kMaxCaseFileBytes = 100u << 20;
      c.text_ = text ? *text : rotoropt::input::reader::read_text_file(path, kMaxCaseFileBytes);
      c.input_ =
          std::make_shared<const rotoropt::input::CaseInput>(rotoropt::input::parse_case(c.text_, path));
      c.space_ = std::make_shared<const rotoropt::section::DesignSpace>(
          *c.input_, rotoropt::section::make_section_model(*c.input_));
    }
    return c;
  }

  std::string path() const { return input_->path; }
  const std::string& text() const { return text_; }
  py::array_t<double> design() const { return to_numpy(space_->x0()); }
  std::vector<std::string> names() const { return space_->names(); }
  py::array_t<double> lower() const { return to_numpy(space_->lower()); }
  py::array_t<double> upper() const { return to_numpy(space_->upper()); }
  py::array_t<double> scale() const { return to_numpy(space_->scale()); }

  py::dict modes(const py::object& design, int count) const {
    return command(design,
                   [&](const Eigen::VectorXd* x) { return rotoropt::commands::modes(*input_, count, x); });
  }

  // As `rotoropt analyze --json`, and `functions` (name → value, the CLI's function names) and `roots`
  // (label → {alpha, omega, damping_ratio}), the keys of the CLI's `stability` list by label.
  py::dict analyze(const py::object& design, bool stability) const {
    rotoropt::commands::Report r = report(
        design, [&](const Eigen::VectorXd* x) { return rotoropt::commands::analyze(*input_, stability, x); });
    py::dict d = to_python(r.json);
    py::dict functions;
    for (const auto& [name, value] : r.functions) functions[py::str(name)] = value;
    d["functions"] = functions;
    py::dict roots;
    if (r.json.contains("stability"))
      for (const Json& root : r.json["stability"]) {
        py::dict one;
        one["alpha"] = root["real"].get<double>();
        one["omega"] = root["imag"].get<double>();
        one["damping_ratio"] = root["damping_ratio"].get<double>();
        roots[py::str(root["label"].get<std::string>())] = one;
      }
    d["roots"] = roots;
    // The multiblade roots (stability_multiblade) keyed by their function names' suffix: "1L_regressive",
    // …, a fixed state by its label (docs/sensitivity.md, "Multiblade roots"), in the list's order.
    py::dict multiblade;
    if (r.json.contains("stability_multiblade")) {
      const int blades = input_->rotor.blades;
      std::map<std::string, int> seen;
      for (const Json& root : r.json["stability_multiblade"]) {
        const std::string label = root["label"].get<std::string>(),
                          type = root["multiblade"].get<std::string>();
        std::string name = label;
        if (type != "fixed") {
          const int n = ++seen[label + "_" + type];
          const bool numbered = (type == "progressive" || type == "regressive") && blades >= 5;
          name += "_" + type + (numbered ? std::to_string(n) : std::string());
        }
        py::dict one;
        one["label"] = label, one["multiblade"] = type;
        one["alpha"] = root["real"].get<double>();
        one["omega"] = root["imag"].get<double>();
        one["damping_ratio"] = root["damping_ratio"].get<double>();
        multiblade[py::str(name)] = one;
      }
    }
    d["multiblade_roots"] = multiblade;
    return d;
  }

  py::dict sensitivity(const py::object& design, const std::string& method,
                       const std::optional<std::vector<std::string>>& functions, double step) const {
    rotoropt::commands::SensitivityCommandOptions o;
    try {
      o.method = rotoropt::sensitivity::parse_method(method);
    } catch (const std::invalid_argument& e) {
      throw rotoropt::InputError(std::string("method: ") + e.what());
    }
    if (functions) o.functions = *functions;
    o.step = step;
    const rotoropt::commands::Report r = report(
        design, [&](const Eigen::VectorXd* x) { return rotoropt::commands::sensitivity(*input_, o, x); });
    py::dict d = to_python(r.json);
    // The gradients as one matrix, (n_functions, n_variables), rows in the order of `functions`.
    const Json& f = r.json["functions"];
    const py::ssize_t n_f = static_cast<py::ssize_t>(f.size());
    const py::ssize_t n_x = static_cast<py::ssize_t>(r.json["design_variables"].size());
    py::array_t<double> jacobian({n_f, n_x});
    auto m = jacobian.mutable_unchecked<2>();
    py::ssize_t k = 0;
    for (const auto& [name, entry] : f.items()) {
      for (py::ssize_t i = 0; i < n_x; ++i)
        m(k, i) = entry["gradient"][static_cast<std::size_t>(i)].get<double>();
      ++k;
    }
    d["jacobian"] = jacobian;
    return d;
  }

  // The behaviour constraints of [optimization] as `rotoropt optimize` poses them (checked against the
  // initial design's analysis, as there): f ≤ bound (upper) or f ≥ bound, g = ±(f − bound)/scale.
  py::list constraints() const {
    std::vector<rotoropt::optimize::BehaviourConstraint> list;
    {
      py::gil_scoped_release release;
      if (!input_->optimization.given)
        throw rotoropt::InputError(input_->path +
                                   ": optimization: missing table (the problem to solve: docs/input.md)");
      const rotoropt::sensitivity::ConditionProblems problems =
          rotoropt::sensitivity::make_condition_problems(*input_);
      const bool stability = !input_->optimization.stability.empty();
      const rotoropt::sensitivity::ConditionPoints base(problems, *space_, space_->x0(), stability, 0, false);
      list = rotoropt::optimize::behaviour_constraints(*input_, base);
    }
    py::list out;
    for (const auto& b : list) {
      py::dict d;
      d["name"] = b.name, d["function"] = b.function, d["bound"] = b.bound, d["upper"] = b.upper;
      d["scale"] = b.scale;
      out.append(d);
    }
    return out;
  }

  const rotoropt::input::CaseInput& input() const { return *input_; }

 private:
  // A command at `design` (None: the initial design) without the GIL.
  template <class Command>
  static rotoropt::commands::Report report(const py::object& design, Command&& run) {
    const std::optional<Eigen::VectorXd> x = design_from(design);
    py::gil_scoped_release release;
    return run(x ? &*x : nullptr);
  }
  // ... its JSON as Python objects.
  template <class Command>
  static py::dict command(const py::object& design, Command&& run) {
    return to_python(report(design, std::forward<Command>(run)).json);
  }

  std::string text_;
  std::shared_ptr<const rotoropt::input::CaseInput> input_;
  std::shared_ptr<const rotoropt::section::DesignSpace> space_;
};

py::dict optimize(const Case& c, const std::string& out, const std::optional<std::string>& optimizer,
                  const std::optional<std::string>& sensitivity, bool resume, const py::object& start) {
  rotoropt::commands::OptimizeCommandOptions o;
  o.out_dir = out;
  o.resume = resume;
  o.case_text = c.text();  // the case as loaded: its file need not be on this machine
  try {
    o.start = design_from(start);
  } catch (const rotoropt::InputError&) {
    throw rotoropt::InputError("start: expected a one-dimensional sequence of numbers");
  }
  try {
    if (optimizer) o.optimizer = rotoropt::optimize::parse_algorithm(*optimizer);
  } catch (const std::invalid_argument& e) {
    throw rotoropt::InputError(std::string("optimizer: ") + e.what());
  }
  try {
    if (sensitivity) o.method = rotoropt::sensitivity::parse_method(*sensitivity);
  } catch (const std::invalid_argument& e) {
    throw rotoropt::InputError(std::string("sensitivity: ") + e.what());
  }
  if (o.method && *o.method == rotoropt::sensitivity::Method::fd_central)
    throw rotoropt::InputError("sensitivity: fd-central is not offered to the optimizer (use fd)");
  std::ostringstream log;
  int status = 0;
  {
    py::gil_scoped_release release;
    status = rotoropt::commands::optimize(c.input(), o, log);
  }
  py::dict result;
  result["exit_status"] = status;
  result["log"] = log.str();
  py::module_ json = py::module_::import("json");
  py::module_ pathlib = py::module_::import("pathlib");
  const py::object text = pathlib.attr("Path")(out).attr("joinpath")("history.json").attr("read_text")();
  result["history"] = json.attr("loads")(text);
  result["optimum"] = py::str((std::filesystem::path(out) / "optimum.toml").string());
  return result;
}

// A sweep of `rotoropt sweep` for rotoropt.study (docs/studies.md): checked as the command checks it
// (sweep_rows::prepare), its points analysed a few at a time (on any process: the case travels as its
// text), and sweep.csv's text built from every point's result by the command's own function
// (sweep_rows::table), so that a study's results.csv is the command's sweep.csv byte for byte.
class SweepPoints {
 public:
  // text: the case file's text (None: read from case_path).
  SweepPoints(const std::string& case_path, const std::vector<std::string>& parameters,
              const std::string& condition, std::optional<int> elements,
              const std::optional<std::string>& text)
      : parameters_(parameters), condition_(condition), elements_(elements) {
    py::gil_scoped_release release;
    constexpr std::uintmax_t kMaxCaseFileBytes = 100u << 20;
    text_ = text ? *text : rotoropt::input::reader::read_text_file(case_path, kMaxCaseFileBytes);
    sweep_ = std::make_shared<const rotoropt::commands::sweep_rows::Sweep>(
        rotoropt::commands::sweep_rows::prepare(case_path, text_, parameters_, condition_, elements_));
  }

  py::tuple state() const { return py::make_tuple(sweep_->path, parameters_, condition_, elements_, text_); }
  const std::string& path() const { return sweep_->path; }
  const std::string& text() const { return text_; }
  const std::vector<std::string>& parameters() const { return parameters_; }
  const std::string& condition() const { return condition_; }
  std::optional<int> elements() const { return elements_; }
  std::size_t size() const { return sweep_->n_points; }
  std::optional<std::string> notice() const { return sweep_->notice; }
  std::vector<std::string> keys() const {
    std::vector<std::string> k;
    for (const auto& p : sweep_->parameters) k.push_back(p.key);
    return k;
  }
  std::vector<std::vector<double>> points() const {
    std::vector<std::vector<double>> v;
    for (std::size_t i = 0; i < sweep_->n_points; ++i)
      v.push_back(rotoropt::commands::sweep_rows::point_values(*sweep_, i));
    return v;
  }

  // The points `indices`, one after the other on this thread, without the GIL.
  py::list analyse(const std::vector<std::size_t>& indices) const {
    for (const std::size_t i : indices)
      if (i >= sweep_->n_points)
        throw py::index_error("sweep point " + std::to_string(i) + " of a grid of " +
                              std::to_string(sweep_->n_points));
    std::vector<rotoropt::commands::sweep_rows::PointResult> results(indices.size());
    {
      py::gil_scoped_release release;
      for (std::size_t k = 0; k < indices.size(); ++k)
        results[k] = rotoropt::commands::sweep_rows::analyse_point(*sweep_, indices[k]);
    }
    py::list out;
    for (const auto& r : results) out.append(to_dict(r));
    return out;
  }

  // sweep.csv's text from the results of every point (dicts of analyse()), in index order.
  std::string csv(const py::list& results) const {
    const std::vector<Result> all = all_results(results);
    py::gil_scoped_release release;
    return rotoropt::commands::sweep_rows::table(*sweep_, all).csv;
  }

  // sweep.json's text (as `rotoropt sweep` writes it, `program` naming the writer) from the same results.
  std::string json(const py::list& results, const std::string& program) const {
    const std::vector<Result> all = all_results(results);
    py::gil_scoped_release release;
    rotoropt::commands::sweep_rows::Table t = rotoropt::commands::sweep_rows::table(*sweep_, all);
    const Json doc = rotoropt::commands::sweep_rows::document(*sweep_, t, program, sweep_->path, condition_);
    rotoropt::require_finite(doc, "sweep.json");
    return doc.dump(1) + "\n";
  }

 private:
  using Result = rotoropt::commands::sweep_rows::PointResult;
  using Root = rotoropt::commands::sweep_rows::Root;
  // Every point's result dict back to the core's result, one per point of the grid.
  std::vector<Result> all_results(const py::list& results) const {
    std::vector<Result> all;
    for (const py::handle& r : results) all.push_back(from_dict(py::reinterpret_borrow<py::dict>(r)));
    if (all.size() != sweep_->n_points)
      throw py::value_error(std::to_string(all.size()) + " results for a grid of " +
                            std::to_string(sweep_->n_points) + " points");
    return all;
  }
  static py::list roots_to_list(const std::vector<Root>& roots) {
    py::list l;
    for (const Root& r : roots) l.append(py::make_tuple(r.label, r.alpha, r.omega));
    return l;
  }
  static std::vector<Root> roots_from(const py::handle& list) {
    std::vector<Root> roots;
    for (const py::handle& r : list) {
      const py::sequence t = py::reinterpret_borrow<py::sequence>(r);
      roots.push_back({t[0].cast<std::string>(), t[1].cast<double>(), t[2].cast<double>()});
    }
    return roots;
  }
  static py::dict to_dict(const Result& r) {
    py::dict d;
    d["status"] = rotoropt::commands::sweep_rows::status_name(r.status);
    d["message"] = r.message;
    d["J"] = r.objective;
    d["hub"] = std::vector<double>(r.hub.begin(), r.hub.end());
    d["trim"] = std::vector<double>(r.trim.begin(), r.trim.end());
    d["roots"] = roots_to_list(r.roots);
    d["multiblade"] = roots_to_list(r.multiblade);
    return d;
  }
  static Result from_dict(const py::dict& d) {
    Result r;
    try {
      r.status = rotoropt::commands::sweep_rows::parse_status(d["status"].cast<std::string>());
    } catch (const std::invalid_argument& e) {
      throw py::value_error(e.what());
    }
    r.message = d["message"].cast<std::string>();
    r.objective = d["J"].cast<double>();
    const auto hub = d["hub"].cast<std::vector<double>>();
    const auto trim = d["trim"].cast<std::vector<double>>();
    if (hub.size() != r.hub.size() || trim.size() != r.trim.size())
      throw py::value_error("a sweep point's result needs 6 hub loads and 7 trim values");
    std::copy(hub.begin(), hub.end(), r.hub.begin());
    std::copy(trim.begin(), trim.end(), r.trim.begin());
    r.roots = roots_from(d["roots"]);
    r.multiblade = roots_from(d["multiblade"]);
    return r;
  }

  std::vector<std::string> parameters_;
  std::string condition_;
  std::optional<int> elements_;
  std::string text_;
  std::shared_ptr<const rotoropt::commands::sweep_rows::Sweep> sweep_;
};

}  // namespace

namespace doc {
// The docstrings: units (docs/input.md: nondimensional, length by R, mass per length by m0, time by 1/Ω;
// angles in degrees; frequencies per rev; box-beam spar dimensions in inches) and numpy shapes.
// The package's docstring, with the units, is python/rotoropt/__init__.py's.
constexpr const char* module = R"(rotoropt's compiled core (pybind11): Case, optimize, InputError and
ConvergenceError, re-exported by the package rotoropt; import them from there (see help(rotoropt)).)";

constexpr const char* case_class = R"(A case file with its free design variables ([design_variables]).

A design is a sequence of n_variables numbers in the units of docs/input.md (nondimensional m_ns,
y_ns, y0 and stiffness scales; b_s, h_s, t_b, t_h in inches), one per name of `names`.)";

constexpr const char* load = R"(Read and check a case file (TOML), as every command reads it; its keys in the
units of docs/input.md (nondimensional; box-beam spar dimensions in inches). text: the file's text
(str), read from `path` if None; `path` then only names the case in messages, so that a case can travel
to another process as its text. InputError names file, key and problem.)";

constexpr const char* path = "the case file's path (str; no units)";
constexpr const char* design =
    "the initial free design vector: float64 array of shape (n_variables,), in the order of `names`, in "
    "the units of docs/input.md (nondimensional; box-beam spar dimensions in inches)";
constexpr const char* names =
    "the free design variables' names, list of n_variables str, e.g. 't_h[3]' (elements from 1 at the "
    "root); the units of each are those of its key in docs/input.md (nondimensional, or inches)";
constexpr const char* lower =
    "the lower side constraints: float64 array of shape (n_variables,), in the units of `design`";
constexpr const char* upper =
    "the upper side constraints: float64 array of shape (n_variables,), in the units of `design`";
constexpr const char* bounds =
    "(lower, upper): two float64 arrays of shape (n_variables,), in the units of `design`";
constexpr const char* scale =
    "the optimizer's scale factor of each variable (docs/model.md §9): float64 array of shape "
    "(n_variables,), in the units of `design`";

constexpr const char* constraints = R"(The [optimization] behaviour constraints as `rotoropt optimize` poses
them, one dict each: name (str), function (a CLI function name), bound and scale (in the function's
units: frequencies and Floquet roots per rev, trim in degrees, autorotation I/I_b nondimensional), upper
(bool: f <= bound, else f >= bound); g = +-(f - bound)/scale.)";

constexpr const char* modes = R"(Rotating natural frequencies (Eq. 5) and mode labels, and the autorotational
inertia (Eq. 6), as `rotoropt modes --json`: frequencies[i] = {label, per_rev (omega/Omega, per rev),
...}, count of them (10 to 1000); autorotation_inertia (nondimensional, by m0 R^3) and
autorotation_inertia_ratio (I/I_b). design: a sequence of shape (n_variables,) in the units of `design`
(None: the initial design).)";

constexpr const char* analyze = R"(The trimmed periodic response, 4/rev hub loads, objective (Eq. 22) and
Floquet roots, as `rotoropt analyze --json` (trim in degrees, hub loads nondimensional, frequencies per
rev, tip_response w, v (by R) and phi (radians) as float64 arrays of shape (11,): [mean, cos psi, sin
psi, ..., cos 5 psi, sin 5 psi]), and two keys of its own:
  functions: {name: float}, every function under the CLI's function names (`rotoropt sensitivity
    --functions`): objective, Fx4 Fy4 Fz4 Mx4 My4 Mz4 (nondimensional), theta0 theta1c theta1s
    shaft_tilt (degrees), autorotation (I/I_b), omega_<label> (per rev), and with stability
    alpha_<label> and omega_stab_<label> (per rev);
  roots: {label: {alpha, omega, damping_ratio}}, the Floquet roots of `stability` keyed by mode
    label, e.g. roots["1L"]["alpha"] (per rev, negative stable) = functions["alpha_1L"].
design: a sequence of shape (n_variables,) in the units of `design` (None: the initial design).)";

constexpr const char* sensitivity = R"(Function values and their design gradients, as `rotoropt sensitivity
--json`: design_variables (n_variables names), functions = {name: {value: float, gradient: float64 array
of shape (n_variables,)}} keyed by the CLI's function names (units as in analyze()["functions"]; gradient
entries per unit of each variable, docs/input.md), method, analyses, timing_s (seconds), and jacobian:
the gradients as one float64 array of shape (n_functions, n_variables), rows in the order of `functions`.
method: direct, adjoint, auto, fd or fd-central; functions: a list of names (None: all); step: the
finite-difference step times each variable's scale factor (nondimensional).)";

constexpr const char* optimize = R"(Run the case's [optimization] problem, as `rotoropt optimize CASE --out
OUT`: exit_status (int: 0 converged, 4 iteration limit, 5 infeasible), log (str, one line per iteration),
history (the dict of OUT/history.json: x of shape (n_variables,) in the units of Case.design, objective
nondimensional) and optimum (str, the path of OUT/optimum.toml). optimizer: slsqp, ccsaq or ipopt;
sensitivity: direct, adjoint, auto or fd. start: the optimizer's first iterate, free values within their
bounds (shape (n_variables,), as Case.design; None: the initial design); the problem stays the case's
(J0, the constraints' scales and the variable scaling from the initial design), history["start"] is
it, and --resume replays only a run of the same start. The case's own text (Case.text) is used, so a
case loaded from text needs no file on disk.)";

constexpr const char* sweep_points = R"(A sweep of `rotoropt sweep CASE --parameter ...` (docs/sweep.md), for
rotoropt.study (docs/studies.md): SweepPoints(case_path, parameters, condition="", elements=None,
text=None) checks it as the command does (InputError: one line); parameters are the command's
--parameter strings ("KEY=START:STOP:STEP" or "KEY=v1,v2,..."), text the case file's text (None: read
from case_path). Pickled as its case text and arguments, so a worker needs no case file.)";
constexpr const char* sweep_analyse = R"(Analyse the points `indices` (grid order, the first parameter
slowest) one after the other, without the GIL: a list of dicts {status ("ok", "no_convergence",
"bad_input"), message, J, hub (6: Fx4 ... Mz4), trim (7: theta0, theta1c, theta1s, shaft and lateral
tilt in degrees, inflow ratio, advance ratio), roots and multiblade (lists of (label, alpha, omega),
per rev)}, the command's numbers.)";
constexpr const char* sweep_csv = R"(The text of sweep.csv from the result dicts of every point, in index
order: the command's own table (the root columns the union over the points), byte for byte.)";

constexpr const char* input_error =
    "Bad input (a ValueError; the CLI's exit status 2): the CLI's one-line message naming file, key "
    "and problem, with the key's units where it has them (docs/input.md).";
constexpr const char* convergence_error =
    "An analysis that did not converge (a RuntimeError; the CLI's exit status 3), naming the residual "
    "(nondimensional) and by how much.";
}  // namespace doc

PYBIND11_MODULE(_core, m) {
  m.doc() = doc::module;
  static py::exception<rotoropt::InputError> input_error(m, "InputError", PyExc_ValueError);
  static py::exception<rotoropt::ConvergenceError> convergence_error(m, "ConvergenceError",
                                                                     PyExc_RuntimeError);
  input_error.attr("__doc__") = doc::input_error;
  convergence_error.attr("__doc__") = doc::convergence_error;
  // Registered by hand, so that the message is exactly the CLI's (what()), with nothing added.
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const rotoropt::InputError& e) {
      input_error(e.what());
    } catch (const rotoropt::ConvergenceError& e) {
      convergence_error(e.what());
    }
  });

  py::class_<Case>(m, "Case", doc::case_class)
      .def_static("load", &Case::load, py::arg("path"), py::arg("text") = py::none(), doc::load)
      .def_property_readonly("path", &Case::path, doc::path)
      .def_property_readonly("text", &Case::text, "the case file's text (str; no units), as loaded")
      .def_property_readonly("design", &Case::design, doc::design)
      .def_property_readonly("names", &Case::names, doc::names)
      .def_property_readonly("lower", &Case::lower, doc::lower)
      .def_property_readonly("upper", &Case::upper, doc::upper)
      .def_property_readonly(
          "bounds", [](const Case& c) { return py::make_tuple(c.lower(), c.upper()); }, doc::bounds)
      .def_property_readonly("scale", &Case::scale, doc::scale)
      .def("constraints", &Case::constraints, doc::constraints)
      .def("modes", &Case::modes, py::arg("design") = py::none(), py::arg("count") = 12, doc::modes)
      .def("analyze", &Case::analyze, py::arg("design") = py::none(), py::arg("stability") = true,
           doc::analyze)
      .def("sensitivity", &Case::sensitivity, py::arg("design") = py::none(), py::arg("method") = "direct",
           py::arg("functions") = py::none(), py::arg("step") = 1e-4, doc::sensitivity);
  m.def("optimize", &optimize, py::arg("case"), py::arg("out"), py::arg("optimizer") = py::none(),
        py::arg("sensitivity") = py::none(), py::arg("resume") = false, py::arg("start") = py::none(),
        doc::optimize);

  py::class_<SweepPoints>(m, "SweepPoints", doc::sweep_points)
      .def(py::init<const std::string&, const std::vector<std::string>&, const std::string&,
                    std::optional<int>, const std::optional<std::string>&>(),
           py::arg("case_path"), py::arg("parameters"), py::arg("condition") = "",
           py::arg("elements") = py::none(), py::arg("text") = py::none())
      .def_property_readonly("path", &SweepPoints::path)
      .def_property_readonly("text", &SweepPoints::text)
      .def_property_readonly("parameters", &SweepPoints::parameters)
      .def_property_readonly("condition", &SweepPoints::condition)
      .def_property_readonly("elements", &SweepPoints::elements)
      .def_property_readonly("notice", &SweepPoints::notice)
      .def_property_readonly("keys", &SweepPoints::keys, "the parameters' keys, the first columns")
      .def_property_readonly("points", &SweepPoints::points, "every point's parameter values, in grid order")
      .def("__len__", &SweepPoints::size)
      .def("analyse", &SweepPoints::analyse, py::arg("indices"), doc::sweep_analyse)
      .def("csv", &SweepPoints::csv, py::arg("results"), doc::sweep_csv)
      .def("json", &SweepPoints::json, py::arg("results"), py::arg("program"),
           "the text of sweep.json (str) from the same result dicts; program: what wrote it")
      .def(py::pickle([](const SweepPoints& s) { return s.state(); },
                      [](const py::tuple& t) {
                        return SweepPoints(t[0].cast<std::string>(), t[1].cast<std::vector<std::string>>(),
                                           t[2].cast<std::string>(), t[3].cast<std::optional<int>>(),
                                           t[4].cast<std::string>());
                      }));
}
