#include "rotoropt/pipeline/analysis.hpp"

#include <fmt/format.h>

#include <cmath>
#include <limits>
#include <memory>
#include <stdexcept>

#include "rotoropt/core/errors.hpp"
#include "rotoropt/pipeline/trim_continuation.hpp"
#include "rotoropt/stability/dynamic_inflow.hpp"

namespace rotoropt::pipeline {

namespace {

// The periodic response and trim; a propulsive trim that fails above kContinuationStart is followed
// in μ from there (trim_continuation.hpp): it either reaches the case's μ, or the branch has a
// fold and the error says where the trim ends (docs/model.md, "Trim envelope").
response::PeriodicResponse solve_response(const input::CaseInput& c, const response::BladeModel& blade,
                                          const response::VehicleModel& vehicle,
                                          const response::ResponseSettings& settings) {
  const response::TrimVariables initial = response::initial_trim(c);
  const double mu = blade.aero.advance_ratio;
  try {
    return response::solve_periodic_response(blade, vehicle, initial, settings);
  } catch (const ConvergenceError& direct) {
    // At a free-stream speed the trim has no fold in μ to follow (docs/model.md, "Trim envelope").
    // Dynamic inflow: no continuation yet (its unknowns are not followed in μ).
    if (vehicle.type != input::TrimType::propulsive || blade.aero.free_stream || !(mu > kContinuationStart) ||
        blade.aero.inflow == input::InflowModel::pitt_peters)
      throw;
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

Problem make_problem(const input::CaseInput& c) {
  Problem p;
  p.input = c;
  p.mesh = structure::make_blade_mesh(c);
  p.section_model = section::make_section_model(c);
  if (c.trim) p.vehicle = response::make_vehicle_model(c);
  p.settings = response::make_response_settings(c);
  const Eigen::VectorXd baseline = section::baseline_design(c);
  p.design_size = static_cast<int>(baseline.size());
  p.baseline_autorotation_inertia = structure::autorotation_inertia<double>(
      p.mesh, section::element_sections<double>(section::as_designed(p.section_model), baseline));
  return p;
}

WarmStart warm_start(const Analysis& a) {
  if (!a.response || a.response->tangent.size() == 0)
    throw std::invalid_argument(
        "warm start: the analysis has no kept tangent (run it with Options::keep_tangent)");
  WarmStart w;
  w.labels = a.blade->basis.labels;
  w.shapes.resize(a.structure.modes.shapes.rows(), a.blade->basis.modes);
  for (int k = 0; k < a.blade->basis.modes; ++k)
    w.shapes.col(k) = a.structure.modes.shapes.col(a.blade->basis.index[k]);
  w.nodes = a.response->nodes;
  w.trim = a.response->trim;
  auto t = std::make_shared<response::ResponseTangent>();
  t->matrix = a.response->tangent;
  t->lu = a.response->lu;
  w.tangent = std::move(t);
  return w;
}

Analysis run(const Problem& p, const Eigen::VectorXd& design, const Options& options, const WarmStart* warm) {
  const input::CaseInput& c = p.input;
  if (design.size() != p.design_size)
    throw std::invalid_argument(
        fmt::format("analysis: the design vector has {} entries, the blade needs {} ({} per element)",
                    design.size(), p.design_size, section::kDesignPerElement));
  if (!design.allFinite()) throw std::invalid_argument("analysis: non-finite entries in the design vector");
  Analysis a;
  a.mesh = p.mesh;
  a.section_model = p.section_model;
  a.design = design;
  a.sections = section::element_sections<double>(a.section_model, design);
  a.structure = structure::analyze_structure(a.mesh, a.sections);
  const double Ib = p.baseline_autorotation_inertia;
  a.autorotation_ratio = a.structure.autorotation_inertia / Ib;
  if (!std::isfinite(a.autorotation_ratio))
    throw ConvergenceError(
        fmt::format("autorotational inertia: non-finite ratio I/I_b (I = {:.3e}, I_b = {:.3e})",
                    a.structure.autorotation_inertia, Ib));
  if (!options.response) return a;
  // A mode count the mesh cannot meet is refused, never filled with fewer modes.
  using structure::Motion;
  const int have =
      static_cast<int>(response::select_modes(a.structure.modes, std::numeric_limits<int>::max(),
                                              {Motion::lag, Motion::flap, Motion::torsion, Motion::axial})
                           .size());
  if (c.analysis.modes > have)
    throw InputError(
        fmt::format("{}: analysis.modes = {}: the {}-element mesh has only {} lag, flap, torsion "
                    "and axial modes",
                    c.path, c.analysis.modes, a.mesh.num_elements(), have));
  if (options.stability) {
    const int have_stab =
        static_cast<int>(response::select_modes(a.structure.modes, std::numeric_limits<int>::max(),
                                                {Motion::lag, Motion::flap, Motion::torsion})
                             .size());
    if (c.analysis.stability_modes > have_stab)
      throw InputError(
          fmt::format("{}: analysis.stability_modes = {}: the {}-element mesh has only {} lag, flap "
                      "and torsion modes",
                      c.path, c.analysis.stability_modes, a.mesh.num_elements(), have_stab));
  }
  a.blade = response::make_blade_model(c, a.mesh, a.structure, a.sections, c.analysis.modes);
  if (!p.vehicle)
    throw InputError(c.path + ": trim: missing required table (needed for the response analysis)");
  response::ResponseSettings settings = p.settings;
  settings.keep_tangent = options.keep_tangent;
  // A warm start carries no dynamic-inflow unknowns: solve such a case from rest.
  if (warm && a.blade->aero.inflow == input::InflowModel::pitt_peters) warm = nullptr;
  if (warm) {
    const int m = a.blade->basis.modes, nn = settings.time.nodes();
    const Eigen::Index n = Eigen::Index(m) * nn +
                           static_cast<Eigen::Index>(response::trim_unknown_names(p.vehicle->type).size());
    if (warm->nodes.rows() != m || warm->nodes.cols() != nn || !warm->tangent ||
        warm->tangent->matrix.rows() != n || warm->tangent->lu.rows() != n)
      throw std::invalid_argument(
          fmt::format("analysis: warm start of {} x {} nodes and a {}-unknown tangent, the problem needs {} "
                      "modes x {} time nodes and {} unknowns",
                      warm->nodes.rows(), warm->nodes.cols(),
                      warm->tangent ? warm->tangent->matrix.rows() : 0, m, nn, n));
    if (warm->labels != a.blade->basis.labels || warm->shapes.rows() != a.structure.modes.shapes.rows())
      throw std::invalid_argument("analysis: warm start from another modal basis (its mode labels differ)");
    // The eigen-solver's sign of each mode shape is arbitrary: align the new modes with the warm
    // start's, flipping its nodal states and (through the signs) its tangent.
    settings.initial_tangent_signs = Eigen::VectorXd::Ones(n);
    settings.initial_nodes = warm->nodes;
    for (int k = 0; k < m; ++k)
      if (a.structure.modes.shapes.col(a.blade->basis.index[k]).dot(warm->shapes.col(k)) < 0.0) {
        settings.initial_nodes.row(k) *= -1.0;
        for (int j = 0; j < nn; ++j) settings.initial_tangent_signs[Eigen::Index(j) * m + k] = -1.0;
      }
    settings.initial_tangent = warm->tangent;
    a.response = response::solve_periodic_response(*a.blade, *p.vehicle, warm->trim, settings);
  } else {
    a.response = solve_response(c, *a.blade, *p.vehicle, settings);
  }
  a.hub = hubloads::hub_loads(*a.blade, *a.response);
  if (!a.hub->amplitude_Nb.allFinite() || !a.hub->mean.allFinite() || !std::isfinite(a.hub->objective))
    throw ConvergenceError("hub loads: non-finite 4/rev hub loads");
  if (!options.stability) return a;
  const stability::PerturbationModel pm(*a.blade, a.mesh, a.structure.modes, *a.response,
                                        c.analysis.stability_modes);
  const stability::StabilitySettings ss = stability_settings(c);
  if (a.blade->aero.inflow == input::InflowModel::pitt_peters) {
    // Dynamic inflow: M, C, K and the inflow coupling from one pass per sample (about the base
    // inflow with its harmonics); the blade frame from the same samples, without the inflow states.
    stability::DynamicInflowStages st =
        stability::dynamic_inflow_stages(pm, stability::inflow_base(*a.blade, *a.response), ss);
    stability::MagnusPropagation prop = stability::magnus_propagate(
        [&](double psi) {
          return stability::state_matrix(stability::interpolate_matrices(st.blade.samples, psi));
        },
        ss.steps);
    a.stability = stability::floquet_roots(pm, std::move(prop));
    a.stability->samples = std::move(st.blade.samples);
    a.multiblade = stability::multiblade_stability(*a.stability, {a.blade->blades}, st.fixed);
    return a;
  }
  a.stability = stability::floquet_stability(pm, ss);
  if (c.analysis.stability_coordinates == input::StabilityCoordinates::multiblade)
    a.multiblade = stability::multiblade_stability(*a.stability, {a.blade->blades});
  return a;
}

bool has_fixed_frame_states(const input::CaseInput& c) {
  return c.aero && c.aero->inflow == input::InflowModel::pitt_peters;
}

stability::StabilitySettings stability_settings(const input::CaseInput& c) {
  return {c.analysis.stability_modes, c.analysis.floquet_steps, c.analysis.floquet_samples};
}

std::optional<stability::InflowBase> inflow_base_of(const Analysis& a) {
  if (!a.blade || !a.response || a.blade->aero.inflow != input::InflowModel::pitt_peters) return std::nullopt;
  return stability::inflow_base(*a.blade, *a.response);
}

Analysis run(const input::CaseInput& c, const Eigen::VectorXd& design, const Options& options) {
  return run(make_problem(c), design, options);
}

}  // namespace rotoropt::pipeline
