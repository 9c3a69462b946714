// The Python module `rotoropt`: a thin layer over the library's commands, for design studies.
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
#include <memory>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "rotoropt/commands/commands.hpp"
#include "rotoropt/core/errors.hpp"
#include "rotoropt/input/case_input.hpp"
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
  static Case load(const std::string& path) {
    Case c;
    {
      py::gil_scoped_release release;
      c.input_ = std::make_shared<const rotoropt::input::CaseInput>(rotoropt::input::read_case(path));
      c.space_ = std::make_shared<const rotoropt::section::DesignSpace>(
          *c.input_, rotoropt::section::make_section_model(*c.input_));
    }
    return c;
  }

  std::string path() const { return input_->path; }
  py::array_t<double> design() const { return to_numpy(space_->x0()); }
  std::vector<std::string> names() const { return space_->names(); }
  py::array_t<double> lower() const { return to_numpy(space_->lower()); }
  py::array_t<double> upper() const { return to_numpy(space_->upper()); }
  py::array_t<double> scale() const { return to_numpy(space_->scale()); }

  py::dict modes(const py::object& design, int count) const {
    return command(design,
                   [&](const Eigen::VectorXd* x) { return rotoropt::commands::modes(*input_, count, x); });
  }

  py::dict analyze(const py::object& design, bool stability) const {
    return command(
        design, [&](const Eigen::VectorXd* x) { return rotoropt::commands::analyze(*input_, stability, x); });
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
    return command(design,
                   [&](const Eigen::VectorXd* x) { return rotoropt::commands::sensitivity(*input_, o, x); });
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
      const rotoropt::pipeline::Problem problem = rotoropt::pipeline::make_problem(*input_);
      const bool stability = !input_->optimization.stability.empty();
      const rotoropt::pipeline::Analysis base =
          rotoropt::pipeline::run(problem, space_->D0(), {true, stability, false});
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
  // A command at `design` (None: the initial design) without the GIL, its JSON as Python objects.
  template <class Command>
  static py::dict command(const py::object& design, Command&& run) {
    const std::optional<Eigen::VectorXd> x = design_from(design);
    Json j;
    {
      py::gil_scoped_release release;
      j = run(x ? &*x : nullptr).json;
    }
    return to_python(j);
  }

  std::shared_ptr<const rotoropt::input::CaseInput> input_;
  std::shared_ptr<const rotoropt::section::DesignSpace> space_;
};

py::dict optimize(const Case& c, const std::string& out, const std::optional<std::string>& optimizer,
                  const std::optional<std::string>& sensitivity, bool resume) {
  rotoropt::commands::OptimizeCommandOptions o;
  o.out_dir = out;
  o.resume = resume;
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

}  // namespace

PYBIND11_MODULE(rotoropt, m) {
  m.doc() = "rotoropt: aeroelastic analysis and optimization of helicopter rotor blades (docs/python.md)";
  static py::exception<rotoropt::InputError> input_error(m, "InputError", PyExc_ValueError);
  static py::exception<rotoropt::ConvergenceError> convergence_error(m, "ConvergenceError",
                                                                     PyExc_RuntimeError);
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

  py::class_<Case>(m, "Case", "A case file with its free design variables ([design_variables])")
      .def_static("load", &Case::load, py::arg("path"), "Read and check a case file (TOML)")
      .def_property_readonly("path", &Case::path)
      .def_property_readonly("design", &Case::design, "the initial free design vector")
      .def_property_readonly("names", &Case::names, "the free design variables' names, e.g. 't_h[3]'")
      .def_property_readonly("lower", &Case::lower, "their lower side constraints")
      .def_property_readonly("upper", &Case::upper, "their upper side constraints")
      .def_property_readonly(
          "bounds", [](const Case& c) { return py::make_tuple(c.lower(), c.upper()); }, "(lower, upper)")
      .def_property_readonly("scale", &Case::scale, "the optimizer's scale factor of each variable")
      .def("constraints", &Case::constraints,
           "the [optimization] behaviour constraints: name, function, bound, upper, scale")
      .def("modes", &Case::modes, py::arg("design") = py::none(), py::arg("count") = 12,
           "rotating natural frequencies (as `rotoropt modes --json`)")
      .def("analyze", &Case::analyze, py::arg("design") = py::none(), py::arg("stability") = true,
           "trimmed response, 4/rev hub loads, objective, Floquet roots (as `rotoropt analyze --json`)")
      .def("sensitivity", &Case::sensitivity, py::arg("design") = py::none(), py::arg("method") = "direct",
           py::arg("functions") = py::none(), py::arg("step") = 1e-4,
           "values and gradients (as `rotoropt sensitivity --json`)");
  m.def("optimize", &optimize, py::arg("case"), py::arg("out"), py::arg("optimizer") = py::none(),
        py::arg("sensitivity") = py::none(), py::arg("resume") = false,
        "run the case's [optimization] (as `rotoropt optimize CASE --out OUT`); returns exit_status, log, "
        "history (history.json) and the optimum.toml path");
}
