#include "rotoropt/pipeline/analysis.hpp"

namespace rotoropt::pipeline {

Analysis run(const input::CaseInput& c, const Eigen::VectorXd& design, const Options& options) {
  Analysis a;
  a.mesh = structure::make_blade_mesh(c);
  a.section_model = section::make_section_model(c);
  a.design = design;
  a.sections = section::element_sections<double>(a.section_model, design);
  a.structure = structure::analyze_structure(a.mesh, a.sections);
  const double Ib = structure::autorotation_inertia<double>(
      a.mesh, section::element_sections<double>(a.section_model, section::baseline_design(c)));
  a.autorotation_ratio = a.structure.autorotation_inertia / Ib;
  if (!options.response) return a;
  a.blade = response::make_blade_model(c, a.mesh, a.structure, a.sections, c.analysis.modes);
  response::ResponseSettings settings = response::make_response_settings(c);
  settings.keep_tangent = options.keep_tangent;
  a.response = response::solve_periodic_response(*a.blade, response::make_vehicle_model(c),
                                                 response::initial_trim(c), settings);
  a.hub = hubloads::hub_loads(*a.blade, *a.response);
  if (!options.stability) return a;
  const stability::PerturbationModel pm(*a.blade, a.mesh, a.structure.modes, *a.response,
                                        c.analysis.stability_modes);
  a.stability = stability::floquet_stability(pm, {c.analysis.stability_modes, c.analysis.floquet_steps});
  return a;
}

}  // namespace rotoropt::pipeline
