#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <stdexcept>

#include "rotoropt/commands/commands.hpp"
#include "rotoropt/core/errors.hpp"
#include "rotoropt/core/output.hpp"
#include "rotoropt/pipeline/analysis.hpp"
#include "rotoropt/section/design.hpp"
#include "rotoropt/section/design_space.hpp"
#include "rotoropt/structure/modes.hpp"

namespace rotoropt::commands {

nlohmann::ordered_json frequencies_json(const structure::RotatingModes& m, int count) {
  nlohmann::ordered_json list = nlohmann::ordered_json::array();
  const int n = std::min<int>(count, static_cast<int>(m.info.size()));
  for (int i = 0; i < n; ++i) {
    const auto& mi = m.info[i];
    // A zero-frequency (rigid-body) mode is labelled and its frequency written as exactly 0, never -0.
    const bool rigid = std::abs(mi.per_rev) < kRigidPerRev;
    list.push_back({{"label", mi.label},
                    {"per_rev", rigid ? 0.0 : mi.per_rev},
                    {"kind", rigid ? "rigid" : (mi.per_rev < 0 ? "divergent" : "elastic")},
                    {"energy_fraction",
                     {{"lag", mi.energy_fraction[0]},
                      {"flap", mi.energy_fraction[1]},
                      {"torsion", mi.energy_fraction[2]},
                      {"axial", mi.energy_fraction[3]}}}});
  }
  return list;
}

Eigen::VectorXd design_of(const input::CaseInput& c, const Eigen::VectorXd* x) {
  if (!x) return section::initial_design(c);
  const section::DesignSpace space(c, section::make_section_model(c));
  if (x->size() != space.size())
    throw InputError(fmt::format("design: expected {} values, one per free design variable of {} (got {})",
                                 space.size(), c.path, x->size()));
  for (int i = 0; i < space.size(); ++i)
    if (!std::isfinite((*x)[i]))
      throw InputError(
          fmt::format("design: {} (entry {}) is not a finite number", space.variables()[i].name, i));
  return space.full_design(*x);
}

Report modes(const input::CaseInput& c, int count, const Eigen::VectorXd* x) {
  const pipeline::Analysis a = pipeline::run(c, design_of(c, x), {false, false});
  const structure::StructureResult& result = a.structure;
  Report r;
  count = std::max(count, 10);
  r.json = {{"case", c.path},
            {"elements", c.blade.elements},
            {"frequencies", frequencies_json(result.modes, count)},
            {"autorotation_inertia", result.autorotation_inertia},
            {"autorotation_inertia_ratio", a.autorotation_ratio}};
  std::string t =
      fmt::format("rotating natural frequencies: {} ({} elements, modes about the undeformed blade)\n",
                  c.path, c.blade.elements);
  t += fmt::format("  {:>4}  {:>10}   {:>6} {:>6} {:>6} {:>6}\n", "mode", "per rev", "lag", "flap", "tors",
                   "axial");
  for (const auto& f : r.json["frequencies"]) {
    const auto& e = f["energy_fraction"];
    t += fmt::format("  {:>4}  {}   {} {} {} {}\n", f["label"].get<std::string>(),
                     format_frequency(f["per_rev"].get<double>(), 4, 10),
                     format_fixed(e["lag"].get<double>(), 3, 6), format_fixed(e["flap"].get<double>(), 3, 6),
                     format_fixed(e["torsion"].get<double>(), 3, 6),
                     format_fixed(e["axial"].get<double>(), 3, 6));
  }
  t += fmt::format("autorotational inertia I = {} m0 R^3, I/I_b = {} (Eq. 6)\n",
                   format_number(result.autorotation_inertia, 5), format_number(a.autorotation_ratio, 4));
  r.table = t;
  return r;
}

void emit(const Report& r, const std::string& json_path) {
  require_finite(r.json);
  const std::string text = r.json.dump(2) + "\n";
  if (json_path == "-") {
    std::cout << text;
    return;
  }
  if (!json_path.empty()) {
    try {
      write_file_atomic(json_path, text);
    } catch (const std::runtime_error& e) {
      throw InputError(fmt::format("--json: {}", e.what()));  // a destination that cannot be written
    }
  }
  std::cout << r.table;
}

}  // namespace rotoropt::commands
