#include "rotoropt/response/trim_limits.hpp"

#include <fmt/format.h>

#include <cmath>
#include <numbers>
#include <utility>

#include "rotoropt/core/angles.hpp"

namespace rotoropt::response {

namespace {
constexpr double kTwoPi = 2.0 * std::numbers::pi;

struct Limit {
  int index;         // into (θ0, θ1c, θ1s, α_s, φ_s, λ)
  const char* name;  // in the field's words, as the message says it
  std::pair<double, double> range;
  bool angle;  // degrees (else a plain ratio)
};

constexpr Limit kLimits[6] = {{0, "collective pitch theta_0", input::kCollectiveRangeDeg, true},
                              {1, "lateral cyclic pitch theta_1c", input::kCyclicRangeDeg, true},
                              {2, "longitudinal cyclic pitch theta_1s", input::kCyclicRangeDeg, true},
                              {3, "shaft tilt alpha_s", input::kTiltRangeDeg, true},
                              {4, "lateral tilt phi_s", input::kTiltRangeDeg, true},
                              {5, "inflow ratio lambda", input::kInflowRatioRange, false}};

double component(const TrimVariables& t, int i) {
  const double v[6] = {t.theta0, t.theta1c, t.theta1s, t.alpha_s, t.phi_s, t.lambda};
  return v[i];
}

// Which of (θ0, θ1c, θ1s, α_s, φ_s, λ) the trim of `type` solves for (periodic_response.cpp).
bool solved_for(input::TrimType type, int i) {
  if (type == input::TrimType::propulsive) return true;
  if (type == input::TrimType::wind_tunnel) return i <= 2 || i == 5;
  return false;
}

}  // namespace

double wrap_angle(double radians) {
  if (!std::isfinite(radians)) return radians;
  const double r = std::remainder(radians, kTwoPi);  // [−π, π]
  return r <= -std::numbers::pi ? r + kTwoPi : r;
}

void wrap_tilts(TrimVariables& t) {
  t.alpha_s = wrap_angle(t.alpha_s);
  t.phi_s = wrap_angle(t.phi_s);
}

std::optional<std::string> trim_limit_violation(const TrimVariables& t, input::TrimType type,
                                                double advance_ratio) {
  for (const Limit& l : kLimits) {
    if (!solved_for(type, l.index)) continue;
    const double scale = l.angle ? kDegreesPerRadian : 1.0;
    const double raw = component(t, l.index) * scale;
    const auto [lo, hi] = l.range;
    if (raw >= lo && raw <= hi) continue;
    const double excess = raw > hi ? raw - hi : lo - raw;
    const char* unit = l.angle ? " deg" : "";
    // A pitch angle is not periodic in the model (the lift is linear in it): it is said as the angle
    // in (−180, 180] deg and the whole turns beyond.
    std::string value = l.angle ? fmt::format("{:.1f} deg", raw) : fmt::format("{:.3g}", raw);
    if (l.angle && std::abs(raw) > 180.0) {
      const double wrapped = wrap_angle(component(t, l.index)) * kDegreesPerRadian;
      const long turns = std::lround((raw - wrapped) / 360.0);
      value = fmt::format("{:.1f} deg {} {} turn{}", wrapped, turns > 0 ? "+" : "-", std::labs(turns),
                          std::labs(turns) == 1 ? "" : "s");
    }
    return fmt::format("trim: {} = {} left its range [{:g}, {:g}]{} by {:.3g}{} at advance_ratio {:.2f}",
                       l.name, value, lo, hi, unit, excess, unit, advance_ratio);
  }
  return std::nullopt;
}

std::optional<std::string> stall_warning(const PeriodicResponse& r, const VehicleModel& vehicle,
                                         double advance_ratio) {
  // Compared at the three decimals it is printed with, so that the line never says "1.200 exceeds 1.2"
  // (C_W/σ = 0.2, the input's largest, trims at 6 C_T/σ = 1.2004 and stays silent).
  const double cl = std::round(mean_lift_coefficient(r.CT_over_sigma) * 1e3) / 1e3;
  if (!(cl > vehicle.stall_lift_coefficient)) return std::nullopt;
  return fmt::format(
      "trim: mean lift coefficient 6 C_T/sigma = {:.3f} exceeds the stall lift coefficient {:.3g} "
      "(aero.stall_lift_coefficient) at advance_ratio {:.2f}; the model has no stall, so the blade "
      "loads are optimistic",
      cl, vehicle.stall_lift_coefficient, advance_ratio);
}

}  // namespace rotoropt::response
