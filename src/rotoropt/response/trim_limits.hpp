// Physical limits of a converged trim (docs/model.md, "Trim limits"). The trim equations (§5) have
// solutions no rotor flies: past the fold of the propulsive branch a second trim with the shaft tilted
// 40-60 deg, a collective of 50-70 deg and an inflow ratio near 0.5 balances the vehicle just as well,
// because the linear aerodynamics has no stall and the in-plane H-force then carries much of the
// weight. The response stage accepts a trim only within the input's own ranges of the controls, tilts
// within ±30 deg, and the inflow ratio within its input range; the periodic tilts are first wrapped
// into (−180, 180] deg.
#pragma once

#include <optional>
#include <string>

#include "rotoropt/input/case_input.hpp"
#include "rotoropt/response/periodic_response.hpp"

namespace rotoropt::response {

// An angle (radians) wrapped into (−π, π].
double wrap_angle(double radians);

// The shaft and lateral tilts wrapped into (−π, π]: the coupled residual depends on them only through
// their sines, cosines and tangent, so the trim is the same one.
void wrap_tilts(TrimVariables& t);

// The one line naming the first trim unknown of `type` that left its range, by how much, the limit and
// the advance ratio; nothing if the trim is within its limits. `t` with its tilts wrapped.
std::optional<std::string> trim_limit_violation(const TrimVariables& t, input::TrimType type,
                                                double advance_ratio);

// The blade-element mean lift coefficient c̄_l = 6 C_T/σ (docs/model.md, "Trim limits").
inline double mean_lift_coefficient(double CT_over_sigma) {
  return 6.0 * CT_over_sigma;
}

// A warning line when c̄_l of the converged trim, to three decimals, exceeds the stall lift coefficient
// (the model has no stall); nothing otherwise.
std::optional<std::string> stall_warning(const PeriodicResponse& r, const VehicleModel& vehicle,
                                         double advance_ratio);

}  // namespace rotoropt::response
