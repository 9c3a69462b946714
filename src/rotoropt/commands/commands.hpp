// The commands of the `rotoropt` program, as library functions (the program itself only parses
// its command line). Each returns the JSON result and a readable text table.
#pragma once

#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "rotoropt/input/case_input.hpp"
#include "rotoropt/sensitivity/sensitivity.hpp"
#include "rotoropt/structure/modes.hpp"

namespace rotoropt::commands {

struct Report {
  nlohmann::ordered_json json;
  std::string table;
  std::string failure;  // non-empty: the command ran but its check failed (one line; kExitCheckFailed)
  // `analyze`: every function of the analysis under its stable name (sensitivity::function_values:
  // objective, Fx4 … Mz4, trim in degrees, autorotation, omega_<label>, alpha_<label>,
  // omega_stab_<label>), for the Python module; not in the JSON, whose keys are kept as they were.
  std::vector<std::pair<std::string, double>> functions;
};

// The design a command analyses: the case's initial design, or, given the free values `x` of the
// case's [design_variables] (section::DesignSpace), that design with them in place. InputError for an
// x of the wrong size or with a non-finite entry, naming the variable.
Eigen::VectorXd design_of(const input::CaseInput& c, const Eigen::VectorXd* x);

// `rotoropt modes`: rotating natural frequencies (Eq. 5), labels, autorotational inertia (Eq. 6), at
// the design of design_of(c, x).
Report modes(const input::CaseInput& c, int count = 12, const Eigen::VectorXd* x = nullptr);

// Emit a report: JSON to `json_path` (atomically) or to stdout for "-", the table to stdout unless
// the JSON goes there. Refuses to write non-finite numbers.
void emit(const Report& r, const std::string& json_path);

}  // namespace rotoropt::commands

namespace rotoropt::commands {

// `rotoropt analyze`: trimmed periodic response, 4/rev hub loads and objective (docs/model.md §3-6).
// At the design of design_of(c, x). A case with [[flight_conditions]] is analysed at each (on at most
// `threads` threads, 0: the machine's cores): {"objective": J, "conditions": [{"name", "weight", the
// single-condition keys}]}; input::condition_case selects one, whose JSON is the single-condition one.
Report analyze(const input::CaseInput& c, bool with_stability = true, const Eigen::VectorXd* x = nullptr,
               int threads = 0);

// `c` with analysis.modes and analysis.stability_modes capped at what its mesh has (analyze and sweep
// print the basis they used; docs/model.md, "Pipeline").
input::CaseInput modes_capped_to_mesh(const input::CaseInput& c);

// Frequencies list as in `modes` (shared by the commands).
nlohmann::ordered_json frequencies_json(const structure::RotatingModes& modes, int count);

}  // namespace rotoropt::commands

namespace rotoropt::commands {

// Exit status of `rotoropt sensitivity --check` when an entry disagrees with the central differences (a
// result, not a bug: 1 is kept for bugs; 4 and 5 are optimize's).
inline constexpr int kExitCheckFailed = 6;

struct SensitivityCommandOptions {
  sensitivity::Method method = sensitivity::Method::direct;
  std::vector<std::string> functions;  // empty: all
  double step = 1e-4;                  // finite-difference step × each variable's scale factor
  // --check: compare `method` with central differences at a step chosen per entry (in the manner of
  // OpenMDAO's check_partials; sensitivity/gradient_check.hpp, the ladder scaled by `step` / 1e-4); an
  // entry fails if it disagrees beyond `tolerance` and beyond the noise estimated for its difference.
  bool check = false;
  double tolerance = 1e-4;
  int threads = 0;  // flight conditions analysed at once (0: the machine's cores)
};

// `rotoropt sensitivity` (docs/sensitivity.md): every function's value and gradient with respect to
// the free design variables of the case's [design_variables] table.
// TEST-ONLY (core/test_hooks.hpp): ROTOROPT_TEST_PERTURB_GRADIENT=<function>:<relative> multiplies
// that function's gradient (of `method`) by 1 + relative, so that tests can make --check fail.
// `x`: the free values to differentiate at (default: the initial design), checked as in design_of.
Report sensitivity(const input::CaseInput& c, const SensitivityCommandOptions& options,
                   const Eigen::VectorXd* x = nullptr);

}  // namespace rotoropt::commands

#include <optional>
#include <ostream>

#include "rotoropt/optimize/nlp.hpp"

namespace rotoropt::commands {

struct OptimizeCommandOptions {
  std::string out_dir;
  std::optional<optimize::Algorithm> optimizer;  // overrides optimization.optimizer
  std::optional<sensitivity::Method> method;     // overrides optimization.sensitivity
  bool resume = false;
  int threads = 0;  // flight conditions analysed at once (0: the machine's cores)
  // The optimizer's first iterate (free values within their bounds), for a multi-start; nothing: the
  // initial design. Part of the recorder's key: --resume replays only a run of the same start.
  std::optional<Eigen::VectorXd> start;
  // The case file's text, for the recorder's key and optimum.toml (nothing: read from c.path), so that a
  // case loaded from its text (a worker without the file) can be optimized.
  std::optional<std::string> case_text;
};

// Exit statuses of `rotoropt optimize` beyond 0 (converged), 2 (bad input) and 3 (an analysis that
// could not be run, or an optimizer that failed).
inline constexpr int kExitIterationLimit = 4;
inline constexpr int kExitInfeasible = 5;

// `rotoropt optimize` (docs/optimization.md): the case's [optimization] problem from its initial
// design (or from o.start); one log line per iteration on `log`; DIR/optimum.toml (the case with the optimum
// design), DIR/history.json. Returns the exit status.
int optimize(const input::CaseInput& c, const OptimizeCommandOptions& o, std::ostream& log);

}  // namespace rotoropt::commands

namespace rotoropt::commands {

// `rotoropt report DIR... [--out OUT]` (docs/report.md): the figures of one or several optimization
// runs (their history.json and recorder) as PNG and SVG, and OUT/index.html, drawn by report/figures.py
// with the system Python (ROTOROPT_PYTHON, default /usr/bin/python3) and matplotlib. OUT defaults to
// DIR/report for one run; several runs need it. Returns the exit status.
int report(const std::vector<std::string>& dirs, const std::string& out, std::ostream& log);

// The Python interpreter of `report`.
std::string report_python();

}  // namespace rotoropt::commands

#include <optional>
#include <ostream>

namespace rotoropt::commands {

struct SweepCommandOptions {
  std::vector<std::string> parameters;  // each "KEY=START:STOP:STEP" or "KEY=v1,v2,..." (sweep_grid.hpp)
  std::string out_dir;                  // for sweep.csv and sweep.json
  int threads = 0;                      // 0: std::thread::hardware_concurrency()
  std::string condition;                // the [[flight_conditions]] entry to sweep about (empty: none)
  std::optional<int> elements;          // re-mesh every point with N equal elements
  std::string program;                  // "rotoropt <version> (commit <commit>)", for sweep.json
};

// `rotoropt sweep CASE` (docs/sweep.md): the analysis of `analyze` with stability at every point of the
// Cartesian product of the parameters' values (the first varies slowest), each point the case file with
// those values set, analysed in parallel; DIR/sweep.csv and DIR/sweep.json, one row per point with its
// status (ok, no_convergence, bad_input). InputError before anything is analysed or written for a bad
// grid, key or value. Returns the exit status (0: the sweep ran, whatever its points' statuses).
int sweep(const std::string& case_path, const SweepCommandOptions& o, std::ostream& log);

}  // namespace rotoropt::commands
