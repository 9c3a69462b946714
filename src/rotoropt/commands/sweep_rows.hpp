// The points and rows of `rotoropt sweep` (docs/sweep.md), as library functions shared by the command
// (its points on TBB threads) and the Python package (rotoropt.study: its points on Dask workers): the
// checked sweep, the analysis of one point, and sweep.csv / sweep.json's points built from the results
// of every point. Both paths build the table with the same function, so their rows are identical.
#pragma once

#include <array>
#include <cstddef>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "rotoropt/commands/sweep_grid.hpp"

namespace rotoropt::commands::sweep_rows {

enum class Status { ok, no_convergence, bad_input };
const char* status_name(Status s);  // "ok", "no_convergence", "bad_input"
int exit_status(Status s);          // 0, 3, 2
// The status named `name`; std::invalid_argument for another name.
Status parse_status(const std::string& name);

struct Root {
  std::string label;
  double alpha = 0.0, omega = 0.0;  // real and imaginary parts, per rev
};

// The analysis of one point: what a row of sweep.csv is made from.
struct PointResult {
  Status status = Status::ok;
  std::string message;  // the failure, or for an ok point the stall warning (if any)
  double objective = 0.0;
  std::array<double, 6> hub{};   // 4/rev amplitudes, Fx4 ... Mz4
  std::array<double, 7> trim{};  // theta0, theta1c, theta1s, shaft tilt, lateral tilt (deg), λ, μ
  std::vector<Root> roots;
  // The multiblade roots (an analysis with `multiblade`), each labelled by its column suffix
  // (sweep_grid::multiblade_column).
  std::vector<Root> multiblade;
};

// A sweep read and checked: the case document (with its flight condition merged), the parameters and
// the re-mesh.
struct Sweep {
  std::string path;  // the case file's name, as the messages give it
  sweep_grid::CaseDocument document;
  std::optional<int> elements;
  std::vector<sweep_grid::Parameter> parameters;
  std::size_t n_points = 0;
  std::optional<std::string> notice;  // the plausibility notice of the base case, if any
};

// Every check of `rotoropt sweep` before anything is analysed (docs/sweep.md, "Bad input"), on the case
// file's text `case_text` named `case_path`: the parameters ("KEY=START:STOP:STEP" or "KEY=v1,v2,..."),
// the condition (empty: none), the case, and every value of every parameter applied on its own.
// InputError, one line, otherwise.
Sweep prepare(const std::string& case_path, const std::string& case_text,
              const std::vector<std::string>& parameters, const std::string& condition,
              std::optional<int> elements);

// The parameters' values at point `index` (the first parameter varying slowest).
std::vector<double> point_values(const Sweep& s, std::size_t index);

// The analysis of `rotoropt analyze` (with stability) at point `index`; a refused or unconverged point
// is a result with its status and message, never an exception.
PointResult analyse_point(const Sweep& s, std::size_t index);

// sweep.csv and sweep.json's columns and points from the results of every point, in index order.
struct Table {
  std::vector<std::string> columns;
  std::string csv;                // the text of sweep.csv
  nlohmann::ordered_json points;  // sweep.json's "points"
  std::size_t n_ok = 0;
  std::string failures;  // one line per failed point: "  point i (KEY = v, ...): status: message\n"
};
Table table(const Sweep& s, const std::vector<PointResult>& results);

// sweep.json (docs/sweep.md) of the table `t` of the sweep `s` of the case `case_path` about the flight
// condition `condition` (empty: none); `program` names what wrote it. Its points moved out of `t`.
nlohmann::ordered_json document(const Sweep& s, Table& t, const std::string& program,
                                const std::string& case_path, const std::string& condition);

}  // namespace rotoropt::commands::sweep_rows
