// The data of `rotoropt report` for a study directory of `python3 -m rotoropt.study` (docs/studies.md,
// docs/report.md "Studies"): DIR/study.json and DIR/results.csv of a multi-start or a Monte Carlo,
// read and checked against each other, as the object that report/report_study.py draws from.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

namespace rotoropt::report {

// A study directory the report draws as a study: DIR/study.json, and neither sweep.json (a sweep
// study, drawn as a sweep) nor history.json (an optimization run).
bool is_study(const std::string& dir);

// study.json of a sweep study DIR, checked against its sweep.json's points: {"kind": "sweep",
// "study", "unit", "size", "ok", "failed"}; null if DIR holds no study.json (a `rotoropt sweep`).
// InputError, one line naming the file and the problem, for a study.json that does not agree.
nlohmann::ordered_json sweep_study(const std::string& dir, const nlohmann::ordered_json& points);

// A multi-start or a Monte Carlo study DIR: study.json's fields and results.csv's rows, checked
// (columns, row count, numbers, statuses, the best start, the violated fractions recomputed from the
// rows). InputError, one line naming the file and the problem, otherwise.
nlohmann::ordered_json study_data(const std::string& dir);

}  // namespace rotoropt::report
