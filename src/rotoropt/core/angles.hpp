// The one pair of angle conversion factors: multiply degrees by kRadiansPerDegree, radians by
// kDegreesPerRadian.
#pragma once

#include <numbers>

namespace rotoropt {

inline constexpr double kRadiansPerDegree = std::numbers::pi / 180.0;
inline constexpr double kDegreesPerRadian = 180.0 / std::numbers::pi;

}  // namespace rotoropt
