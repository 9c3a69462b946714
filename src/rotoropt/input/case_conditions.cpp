// [[flight_conditions]] (docs/input.md, "Flight conditions"): each condition is [flight] and [trim]
// with the condition's own keys over them, read by the same readers as the tables themselves through a
// layered view (toml_reader.hpp), so that every key keeps its range, its line and its table's name.
#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <string>
#include <vector>

#include "rotoropt/core/errors.hpp"
#include "rotoropt/input/case_schema.hpp"

namespace rotoropt::input {
namespace schema {
namespace {

constexpr std::size_t kMaxConditions = 64;
constexpr std::size_t kMaxNameLength = 40;

// The one of the pair advance_ratio / flight_speed that `key` excludes, or "".
std::string_view partner_of(std::string_view key) {
  if (key == "advance_ratio") return "flight_speed";
  if (key == "flight_speed") return "advance_ratio";
  return {};
}

}  // namespace

std::vector<FlightConditionInput> read_flight_conditions(const TableView& top) {
  std::vector<FlightConditionInput> out;
  const toml::node* node = top.find("flight_conditions");
  if (node == nullptr) return out;
  const auto* list = node->as_array();
  if (list == nullptr || list->empty() || !list->is_array_of_tables())
    top.fail(node, "flight_conditions", "expected an array of tables, [[flight_conditions]]");
  if (list->size() > kMaxConditions)
    top.fail(node, "flight_conditions",
             fmt::format("at most {} conditions (got {})", kMaxConditions, list->size()));

  // The tables under the conditions: their own keys are checked here, once.
  const toml::table empty;
  const std::optional<TableView> flight = find_table(top, "flight");
  const std::optional<TableView> trim = find_table(top, "trim");
  if (flight) check_unknown_keys(*flight, flight_keys());
  if (trim) check_unknown_keys(*trim, trim_keys());
  const TableView flight_base = flight ? *flight : TableView{top.file, &empty, "flight"};
  const TableView trim_base = trim ? *trim : TableView{top.file, &empty, "trim"};

  std::vector<std::string_view> known{"name", "weight"};
  known.insert(known.end(), flight_keys().begin(), flight_keys().end());
  known.insert(known.end(), trim_keys().begin(), trim_keys().end());
  for (std::size_t i = 0; i < list->size(); ++i) {
    const TableView ct{top.file, (*list)[i].as_table(), fmt::format("flight_conditions[{}]", i)};
    check_unknown_keys(ct, known);
    FlightConditionInput fc;
    const toml::node* nn = ct.find("name");
    if (nn == nullptr) ct.missing("name");
    const auto* name = nn->as_string();
    if (name == nullptr)
      ct.fail(nn, ct.path("name"), fmt::format("expected a string, got {}", type_name(*nn)));
    fc.name = name->get();
    const bool valid = !fc.name.empty() && fc.name.size() <= kMaxNameLength &&
                       std::all_of(fc.name.begin(), fc.name.end(), [](unsigned char ch) {
                         return std::isalnum(ch) || ch == '_' || ch == '-';
                       });
    if (!valid)
      ct.fail(nn, ct.path("name"),
              fmt::format("\"{}\" is not a condition name (1 to {} of A-Z, a-z, 0-9, _ and -)", fc.name,
                          kMaxNameLength));
    for (const auto& prev : out)
      if (prev.name == fc.name)
        ct.fail(nn, ct.path("name"), fmt::format("condition \"{}\" is given twice", fc.name));
    fc.weight = get_number(ct, "weight", closed(0.0, 1e6), fc.weight);
    fc.at = where_of(ct, nn, ct.path("name"));

    // [flight] under the condition: a speed the condition gives hides the base's other one.
    TableView fv = ct;
    fv.under = &flight_base;
    for (std::string_view k : flight_keys())
      if (ct.table->get(k) != nullptr) fv.hidden.push_back(partner_of(k));
    fc.flight = read_flight(fv);
    TableView tv = ct;
    tv.under = &trim_base;
    fc.trim = read_trim(tv);
    out.push_back(std::move(fc));
  }
  if (std::none_of(out.begin(), out.end(), [](const FlightConditionInput& fc) { return fc.weight > 0.0; }))
    top.fail(node, "flight_conditions",
             "every condition has weight 0: at least one must weigh in the objective");
  return out;
}

void check_condition_names(const CaseInput& c) {
  for (const auto& s : c.optimization.stability)
    for (const auto& name : s.conditions) {
      const bool known = std::any_of(c.conditions.begin(), c.conditions.end(),
                                     [&](const FlightConditionInput& fc) { return fc.name == name; });
      if (known) continue;
      std::string names;
      for (const auto& fc : c.conditions) names += fmt::format("{}{}", names.empty() ? "" : ", ", fc.name);
      throw InputError(fmt::format(
          "{}: unknown flight condition \"{}\" ({})", s.conditions_at, name,
          names.empty() ? "the case has no [[flight_conditions]]" : "the case's conditions: " + names));
    }
}

}  // namespace schema

CaseInput condition_case(const CaseInput& c, std::size_t i) {
  if (c.conditions.empty()) {
    if (i != 0) throw std::invalid_argument("condition_case: a single-condition case has only condition 0");
    return c;
  }
  if (i >= c.conditions.size()) throw std::invalid_argument("condition_case: no such condition");
  CaseInput out = c;
  out.flight = c.conditions[i].flight;
  out.trim = c.conditions[i].trim;
  out.condition = c.conditions[i].name;
  out.conditions.clear();
  return out;
}

std::size_t condition_index(const CaseInput& c, const std::string& name) {
  std::string names;
  for (std::size_t i = 0; i < c.conditions.size(); ++i) {
    if (c.conditions[i].name == name) return i;
    names += fmt::format("{}{}", names.empty() ? "" : ", ", c.conditions[i].name);
  }
  throw InputError(fmt::format(
      "{}: --condition: unknown flight condition \"{}\" ({})", c.path, name,
      names.empty() ? "the case has no [[flight_conditions]]" : "the case's conditions: " + names));
}

}  // namespace rotoropt::input
