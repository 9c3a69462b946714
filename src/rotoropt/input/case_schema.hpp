// The case schema, table by table (docs/input.md): each reader checks one table of the case file with
// the generic TOML reader and returns its part of CaseInput. Internal to the library (toml++ is a
// private dependency). [rotor], [blade], [design] and [design_variables] are read in case_input.cpp,
// the rest in case_schema_analysis.cpp.
#pragma once

#include <optional>
#include <string_view>
#include <vector>

#include "rotoropt/input/case_input.hpp"
#include "rotoropt/input/toml_reader.hpp"

namespace rotoropt::input::schema {

using namespace rotoropt::input::reader;

AeroInput read_aero(const TableView& t);
// The keys of [flight] and of [trim] (a flight condition may set any of them).
const std::vector<std::string_view>& flight_keys();
const std::vector<std::string_view>& trim_keys();
FlightInput read_flight(const TableView& t);
TrimInput read_trim(const TableView& t);
AnalysisInput read_analysis(const TableView& t);
// analysis.plausibility of the [analysis] table `t`, if given (parse_case reads it before the rest).
std::optional<Plausibility> read_plausibility(const TableView& t);
OptimizationInput read_optimization(const TableView& t);
// [[flight_conditions]] of the document `top` (empty without it), each condition's keys over [flight]
// and [trim]; the condition names of [optimization.stability] are checked against them (case_conditions.cpp).
std::vector<FlightConditionInput> read_flight_conditions(const TableView& top);
void check_condition_names(const CaseInput& c);

}  // namespace rotoropt::input::schema
