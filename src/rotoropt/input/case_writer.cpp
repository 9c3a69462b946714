#include "rotoropt/input/case_writer.hpp"

#include <fmt/format.h>

#include <toml++/toml.h>
#include <sstream>
#include <stdexcept>

#include "rotoropt/core/errors.hpp"

namespace rotoropt::input {

std::string case_with_design(const std::string& toml_text, const std::string& name, const CaseInput& c,
                             const Eigen::VectorXd& D, const std::string& header) {
  const int n = c.blade.elements;
  if (D.size() != kDesignPerElement * n)
    throw std::invalid_argument(
        fmt::format("case_with_design: design has {} entries, expected {}", D.size(), kDesignPerElement * n));
  toml::table root;
  try {
    root = toml::parse(std::string_view{toml_text}, std::string_view{name});
  } catch (const toml::parse_error& e) {
    throw InputError(fmt::format("{}: {}", name, e.description()));
  }
  const DesignVariableNames& names = design_variable_names(c.blade.section);
  auto column = [&](int j) {
    toml::array a;
    for (int e = 0; e < n; ++e) a.push_back(D[kDesignPerElement * e + j]);
    return a;
  };
  if (!root.contains("design") || !root["design"].is_table()) root.insert_or_assign("design", toml::table{});
  toml::table& design = *root["design"].as_table();
  const bool box = c.blade.section == SectionKind::boxbeam;
  if (box && c.blade.boxbeam->baseline_b_s.empty()) {
    // The initial spar stays the baseline (m0, I_b of Eq. 6) of the blade with the new dimensions.
    toml::table& bx = *root["blade"].as_table()->get("boxbeam")->as_table();
    const BoxBeamInput& b = *c.blade.boxbeam;
    const std::pair<const char*, const std::vector<double>*> base[4] = {{"baseline_b_s", &b.b_s},
                                                                        {"baseline_h_s", &b.h_s},
                                                                        {"baseline_t_b", &b.t_b},
                                                                        {"baseline_t_h", &b.t_h}};
    for (const auto& [key, v] : base) {
      toml::array a;
      for (double x : *v) a.push_back(x);
      bx.insert_or_assign(key, a);
    }
  }
  for (int j = 0; j < kDesignPerElement; ++j) {
    if (box && j >= 2) {
      toml::table& bx = *root["blade"].as_table()->get("boxbeam")->as_table();
      bx.insert_or_assign(names[j], column(j));
    } else {
      design.insert_or_assign(names[j], column(j));
    }
  }
  std::ostringstream out;
  std::istringstream lines(header);
  for (std::string line; std::getline(lines, line);) out << "# " << line << "\n";
  out << root << "\n";
  return out.str();
}

}  // namespace rotoropt::input
