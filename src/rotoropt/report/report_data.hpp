// The data of `rotoropt report` (docs/report.md): each optimization run's history.json and recorder, or
// each sweep's sweep.json, gathered into one JSON document that the figure script (report/figures.py)
// draws from.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace rotoropt::report {

// One run directory, as written by `rotoropt optimize --out DIR`: its history.json and the
// recorder's per-iteration timing (analysis against sensitivity). InputError, one line naming the
// file and the problem, for a directory that is not such a run.
nlohmann::ordered_json run_data(const std::string& dir);

// One sweep directory, as written by `rotoropt sweep --out DIR`: its sweep.json (docs/sweep.md) with
// the folder's name as its label. InputError, one line naming the file and the problem, otherwise.
nlohmann::ordered_json sweep_data(const std::string& dir);

// {"format": "rotoropt-report-data", "version": 1, "runs": [run_data(d) for d in dirs]}; for sweeps
// (every DIR holds sweep.json and no history.json) "kind": "sweep" and "sweeps": [sweep_data(d) ...]
// instead; for one study of python3 -m rotoropt.study (study_data.hpp) its "kind" and "study".
// InputError for a mix of sweeps and runs, or a study with other directories.
nlohmann::ordered_json report_data(const std::vector<std::string>& dirs);

// The unit of a design quantity ("m_ns" → "m0", "b_s" → "in", ...).
std::string design_unit(const std::string& quantity);

}  // namespace rotoropt::report
