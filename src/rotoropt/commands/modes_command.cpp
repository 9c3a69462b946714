#include <fmt/format.h>

#include <algorithm>
#include <iostream>

#include "rotoropt/commands/commands.hpp"
#include "rotoropt/core/output.hpp"
#include "rotoropt/pipeline/analysis.hpp"
#include "rotoropt/section/design.hpp"
#include "rotoropt/structure/modes.hpp"

namespace rotoropt::commands {

nlohmann::ordered_json frequencies_json(const structure::RotatingModes& m, int count) {
  nlohmann::ordered_json list = nlohmann::ordered_json::array();
  const int n = std::min<int>(count, static_cast<int>(m.info.size()));
  for (int i = 0; i < n; ++i) {
    const auto& mi = m.info[i];
    list.push_back({{"label", mi.label},
                    {"per_rev", mi.per_rev},
                    {"energy_fraction",
                     {{"lag", mi.energy_fraction[0]},
                      {"flap", mi.energy_fraction[1]},
                      {"torsion", mi.energy_fraction[2]},
                      {"axial", mi.energy_fraction[3]}}}});
  }
  return list;
}

nlohmann::ordered_json frequencies_json_of(const input::CaseInput& c, int count) {
  const auto mesh = structure::make_blade_mesh(c);
  const auto sec =
      section::element_sections<double>(section::make_section_model(c), section::initial_design(c));
  return frequencies_json(structure::rotating_modes(mesh, structure::assemble_structure<double>(mesh, sec)),
                          count);
}

Report modes(const input::CaseInput& c, int count) {
  const pipeline::Analysis a = pipeline::run(c, {false, false});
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
    t += fmt::format("  {:>4}  {:>10.4f}   {:>6.3f} {:>6.3f} {:>6.3f} {:>6.3f}\n",
                     f["label"].get<std::string>(), f["per_rev"].get<double>(), e["lag"].get<double>(),
                     e["flap"].get<double>(), e["torsion"].get<double>(), e["axial"].get<double>());
  }
  t += fmt::format("autorotational inertia I = {:.5f} m0 R^3, I/I_b = {:.4f} (Eq. 6)\n",
                   result.autorotation_inertia, a.autorotation_ratio);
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
  if (!json_path.empty()) write_file_atomic(json_path, text);
  std::cout << r.table;
}

}  // namespace rotoropt::commands
