// Direct sensitivities of the multiblade Floquet roots (docs/sensitivity.md, "Multiblade roots"),
// with and without the Pitt–Peters inflow states: per design variable the change of the samples of
// M, C, K (and of the fixed-frame coupling B_ν, F_p, F_v, F_a, F_ν and D̄_f) from the tangent passes
// (tangent_sensitivity.hpp), then that of A(ψ) at every Magnus point of the multiblade period, of
// each Magnus step (L_exp(Ω_j, dΩ_j)), and of each multiplier of Φ_MB through its left and right
// eigenvectors (multiblade_core.hpp): the derivative of the discrete function computed, the same
// samples, interpolation and steps.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "rotoropt/sensitivity/floquet_sensitivity.hpp"
#include "rotoropt/stability/dynamic_inflow.hpp"
#include "rotoropt/stability/multiblade.hpp"

namespace rotoropt::sensitivity {

struct MultibladeRootSensitivity {
  std::string label, multiblade;
  int harmonic = 0;
  Eigen::RowVectorXd dreal, dimag;  // dα, dω per rev, per variable
};

// One entry per root of `mb` (same order), columns per variable of `s` (the blade-model sensitivity of
// pm.model(), one BaseStateDerivative each). `blade` is the blade-frame result `mb` was built from (its
// samples, and its Magnus steps for the blockwise path); `base` the base inflow of the Pitt–Peters
// states (mb then the result of multiblade_stability(blade, {blades}, dynamic_inflow_stages(pm, *base,
// settings).fixed)), nullptr without fixed-frame states. std::invalid_argument on mismatched sizes;
// ConvergenceError for a root with a repeated multiplier (locked real pairs at coalescence: no
// derivative).
std::vector<MultibladeRootSensitivity> multiblade_root_sensitivity(
    const stability::PerturbationModel& pm, const stability::FloquetResult& blade,
    const stability::MultibladeResult& mb, const stability::InflowBase* base,
    const stability::StabilitySettings& settings, const BladeModelSensitivity& s,
    const std::vector<BaseStateDerivative>& dbase);

}  // namespace rotoropt::sensitivity
