// Spanwise distributions of the case file: a number (uniform) or values at stations, linear between.
#pragma once

#include <vector>

#include "rotoropt/input/case_input.hpp"

namespace rotoropt::section {

// Value of the piecewise-linear distribution at blade fraction s (clamped to [0, 1]).
double value_at(const input::Distribution& d, const std::vector<double>& station, double s);
// Exact mean of the piecewise-linear distribution over [a, b] (fractions of blade length).
double mean_over(const input::Distribution& d, const std::vector<double>& station, double a, double b);

}  // namespace rotoropt::section
