// The analysis pipeline as one call: case input → section properties and design → structure and
// modes → aerodynamics → periodic response and trim → hub loads → stability. Each stage stays a
// plain function of its inputs; this only strings them together for a given design vector, for the
// commands, the benchmarks and (later) the sensitivity and optimization stages.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <vector>

#include "rotoropt/hubloads/hub_loads.hpp"
#include "rotoropt/input/case_input.hpp"
#include "rotoropt/response/modal_residual.hpp"
#include "rotoropt/response/periodic_response.hpp"
#include "rotoropt/section/design.hpp"
#include "rotoropt/stability/floquet.hpp"
#include "rotoropt/structure/blade_structure.hpp"
#include "rotoropt/structure/modes.hpp"

namespace rotoropt::pipeline {

struct Options {
  bool response = true;      // periodic response, trim and hub loads (needs [aero], [flight], [trim])
  bool stability = true;     // Floquet stability (needs the response)
  bool keep_tangent = true;  // the exact response tangent at the solution, for sensitivities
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
  std::optional<stability::FloquetResult> stability;
};

Analysis run(const input::CaseInput& c, const Eigen::VectorXd& design, const Options& options);
inline Analysis run(const input::CaseInput& c, const Options& options = {}) {
  return run(c, section::initial_design(c), options);
}

}  // namespace rotoropt::pipeline
