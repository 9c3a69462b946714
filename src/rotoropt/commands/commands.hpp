// The commands of the `rotoropt` program, as library functions (the program itself only parses
// its command line). Each returns the JSON result and a readable text table.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "rotoropt/input/case_input.hpp"

namespace rotoropt::commands {

struct Report {
  nlohmann::ordered_json json;
  std::string table;
};

// `rotoropt modes`: rotating natural frequencies (Eq. 5), labels, autorotational inertia (Eq. 6).
Report modes(const input::CaseInput& c, int count = 12);

// Emit a report: JSON to `json_path` (atomically) or to stdout for "-", the table to stdout unless
// the JSON goes there. Refuses to write non-finite numbers.
void emit(const Report& r, const std::string& json_path);

}  // namespace rotoropt::commands

namespace rotoropt::commands {

// `rotoropt analyze`: trimmed periodic response, 4/rev hub loads and objective (docs/model.md §3-6).
Report analyze(const input::CaseInput& c, bool with_stability = true);

// Frequencies list as in `modes` (shared by the commands).
nlohmann::ordered_json frequencies_json_of(const input::CaseInput& c, int count);

}  // namespace rotoropt::commands
