// The analysis pipeline as one call: case input → section properties and design → structure and
// modes → aerodynamics → periodic response and trim → hub loads → stability. Each stage stays a
// plain function of its inputs; this only strings them together for a given design vector, for the
// commands, the benchmarks and the sensitivity and optimization stages.
//
// A Problem holds what does not change with the design (the case, the mesh, the section model, the
// vehicle model, the response settings and I_b of Eq. 6), so that run(problem, D, ...) does only
// the design-dependent work. A WarmStart starts the coupled Newton iteration from a converged state
// (nodal states and controls) with that state's factorized tangent as the modified-Newton matrix
// (docs/model.md, "Warm start"), for finite-difference sensitivities and the optimizer.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "rotoropt/hubloads/hub_loads.hpp"
#include "rotoropt/input/case_input.hpp"
#include "rotoropt/response/modal_residual.hpp"
#include "rotoropt/response/periodic_response.hpp"
#include "rotoropt/section/design.hpp"
#include "rotoropt/stability/dynamic_inflow.hpp"
#include "rotoropt/stability/floquet.hpp"
#include "rotoropt/stability/multiblade.hpp"
#include "rotoropt/structure/blade_structure.hpp"
#include "rotoropt/structure/modes.hpp"

namespace rotoropt::pipeline {

struct Options {
  bool response = true;      // periodic response, trim and hub loads (needs [aero], [flight], [trim])
  bool stability = true;     // Floquet stability (needs the response)
  bool keep_tangent = true;  // the exact response tangent at the solution, for sensitivities
};

struct Problem {
  input::CaseInput input;
  structure::BladeMesh mesh;
  section::SectionModel section_model;
  std::optional<response::VehicleModel> vehicle;  // with a [trim] table
  response::ResponseSettings settings;            // time mesh, tolerance, iterations
  double baseline_autorotation_inertia = 0.0;     // I_b, Eq. (6): the baseline design
  int design_size = 0;                            // 6 per element (section::kDesignPerElement)
};
Problem make_problem(const input::CaseInput& c);

// A converged state to start from: the response nodes (modes × time nodes), the trim, and the
// factorized coupled tangent there (shared, not copied, between the analyses that use it).
struct WarmStart {
  std::vector<std::string> labels;  // the response basis (must match the new one)
  Eigen::MatrixXd shapes;           // its mode shapes (free DOFs × modes), to align signs
  Eigen::MatrixXd nodes;
  response::TrimVariables trim;
  std::shared_ptr<const response::ResponseTangent> tangent;
};
struct Analysis {
  structure::BladeMesh mesh;
  section::SectionModel section_model;
  Eigen::VectorXd design;
  std::vector<section::SectionProperties<double>> sections;
  structure::StructureResult structure;
  double autorotation_ratio = 0.0;  // I / I_b, Eq. (6)
  std::optional<response::BladeModel> blade;
  std::optional<response::PeriodicResponse> response;
  std::optional<hubloads::HubLoads> hub;
  std::optional<stability::FloquetResult> stability;      // blade frame (also with multiblade: sensitivities)
  std::optional<stability::MultibladeResult> multiblade;  // analysis.stability_coordinates = "multiblade"
};

// Whether a case's multiblade stage has fixed-frame states (docs/model.md §7, "Multiblade
// coordinates"): the Pitt–Peters inflow states (stability/dynamic_inflow.hpp). Without them the
// multiblade roots have the blade-frame roots' α, and the blade-frame stability functions and their
// sensitivities are exact for them.
bool has_fixed_frame_states(const input::CaseInput& c);

// The stability stage's settings of a case (its stability modes, Floquet steps and samples).
stability::StabilitySettings stability_settings(const input::CaseInput& c);
// The base inflow of the multiblade stage's inflow states (stability::inflow_base of the response) for
// an analysis with dynamic inflow; nothing otherwise.
std::optional<stability::InflowBase> inflow_base_of(const Analysis& a);

// The converged state of an analysis run with Options::keep_tangent (std::invalid_argument otherwise).
WarmStart warm_start(const Analysis& a);

// std::invalid_argument: a design vector of the wrong size or with non-finite entries, a warm start
// whose size does not match the problem. InputError: a mode count the mesh cannot meet.
Analysis run(const Problem& problem, const Eigen::VectorXd& design, const Options& options,
             const WarmStart* warm = nullptr);
Analysis run(const input::CaseInput& c, const Eigen::VectorXd& design, const Options& options);
inline Analysis run(const input::CaseInput& c, const Options& options = {}) {
  return run(c, section::initial_design(c), options);
}

}  // namespace rotoropt::pipeline
