#include "rotoropt/section/distribution.hpp"

#include <algorithm>

namespace rotoropt::section {

double value_at(const input::Distribution& d, const std::vector<double>& station, double s) {
  if (d.values.size() == 1) return d.values[0];
  s = std::clamp(s, station.front(), station.back());
  const auto it = std::upper_bound(station.begin(), station.end(), s);
  const std::size_t j =
      std::min<std::size_t>(std::max<std::ptrdiff_t>(it - station.begin(), 1), station.size() - 1);
  const double t = (s - station[j - 1]) / (station[j] - station[j - 1]);
  return d.values[j - 1] + t * (d.values[j] - d.values[j - 1]);
}

double mean_over(const input::Distribution& d, const std::vector<double>& station, double a, double b) {
  if (d.values.size() == 1) return d.values[0];
  // Trapezoids between the break points inside [a, b] integrate the linear pieces exactly.
  std::vector<double> pts{a};
  for (double s : station)
    if (s > a && s < b) pts.push_back(s);
  pts.push_back(b);
  double integral = 0.0;
  for (std::size_t i = 1; i < pts.size(); ++i)
    integral +=
        0.5 * (value_at(d, station, pts[i - 1]) + value_at(d, station, pts[i])) * (pts[i] - pts[i - 1]);
  return integral / (b - a);
}

}  // namespace rotoropt::section
