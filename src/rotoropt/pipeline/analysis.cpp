#include "rotoropt/pipeline/analysis.hpp"

#include <fmt/format.h>

#include <cmath>

#include "rotoropt/core/errors.hpp"
#include "rotoropt/pipeline/trim_continuation.hpp"

namespace rotoropt::pipeline {

namespace {

// The periodic response and trim; a propulsive trim that fails above kContinuationStart is followed
// in μ from there (trim_continuation.hpp): it either reaches the case's μ, or the branch has a
// fold and the error says where the trim ends (docs/model.md, "Trim envelope").
response::PeriodicResponse solve_response(const input::CaseInput& c, const response::BladeModel& blade,
                                          const response::ResponseSettings& settings) {
  const response::VehicleModel vehicle = response::make_vehicle_model(c);
  const response::TrimVariables initial = response::initial_trim(c);
  const double mu = blade.aero.advance_ratio;
  try {
    return response::solve_periodic_response(blade, vehicle, initial, settings);
  } catch (const ConvergenceError& direct) {
    if (vehicle.type != input::TrimType::propulsive || !(mu > kContinuationStart)) throw;
    TrimContinuation path;
    try {
      path = continue_propulsive_trim(blade, vehicle, initial, settings, kContinuationStart, mu);
    } catch (const ConvergenceError&) {
      throw direct;  // no trim at the start either: the direct failure is the one to report
    }
    if (!path.reached) {
      if (path.fold)
        throw ConvergenceError(fmt::format("no propulsive trim beyond mu = {:.3f}: {} (direct solution: {})",
                                           path.mu_limit, path.reason, direct.what()));
      throw ConvergenceError(fmt::format("propulsive trim at mu = {:.3f}: {} (direct solution: {})", mu,
                                         path.reason, direct.what()));
    }
    response::ResponseSettings warm = settings;
    warm.initial_nodes = path.nodes;
    return response::solve_periodic_response(blade, vehicle, path.trim, warm);
  }
}

}  // namespace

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
  if (!std::isfinite(a.autorotation_ratio))
    throw ConvergenceError(
        fmt::format("autorotational inertia: non-finite ratio I/I_b (I = {:.3e}, I_b = {:.3e})",
                    a.structure.autorotation_inertia, Ib));
  if (!options.response) return a;
  a.blade = response::make_blade_model(c, a.mesh, a.structure, a.sections, c.analysis.modes);
  response::ResponseSettings settings = response::make_response_settings(c);
  settings.keep_tangent = options.keep_tangent;
  a.response = solve_response(c, *a.blade, settings);
  a.hub = hubloads::hub_loads(*a.blade, *a.response);
  if (!a.hub->amplitude_Nb.allFinite() || !a.hub->mean.allFinite() || !std::isfinite(a.hub->objective))
    throw ConvergenceError("hub loads: non-finite 4/rev hub loads");
  if (!options.stability) return a;
  const stability::PerturbationModel pm(*a.blade, a.mesh, a.structure.modes, *a.response,
                                        c.analysis.stability_modes);
  a.stability = stability::floquet_stability(pm, {c.analysis.stability_modes, c.analysis.floquet_steps});
  return a;
}

}  // namespace rotoropt::pipeline
