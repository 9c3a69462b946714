#include "rotoropt/sensitivity/trim_rows.hpp"

#include <map>
#include <stdexcept>

namespace rotoropt::sensitivity {

int control_of(const std::string& trim_unknown) {
  static const std::map<std::string, int> m = {{"theta0", 0},     {"theta1c", 1},       {"theta1s", 2},
                                               {"shaft_tilt", 4}, {"lateral_tilt", -1}, {"inflow_ratio", 3}};
  const auto it = m.find(trim_unknown);
  if (it == m.end()) throw std::invalid_argument("sensitivity: unknown trim unknown '" + trim_unknown + "'");
  return it->second;
}

Eigen::MatrixXd trim_equation_rows(const pipeline::Problem& problem, const pipeline::Analysis& a) {
  const response::PeriodicResponse& r = *a.response;
  const int m = a.blade->basis.modes, nx = m * r.time.nodes();
  const int nt = static_cast<int>(r.trim_unknowns.size());
  if (nt == 0) return Eigen::MatrixXd::Zero(0, 8);
  const int ni = static_cast<int>(r.inflow.size());  // dynamic inflow: its unknowns follow the trim's
  Eigen::VectorXd z(nx + nt + ni);
  z.head(nx) = Eigen::Map<const Eigen::VectorXd>(r.nodes.data(), nx);
  z.tail(ni) = r.inflow;
  const response::TrimVariables t = r.trim;
  const double* tv[6] = {&t.theta0, &t.theta1c, &t.theta1s, &t.alpha_s, &t.phi_s, &t.lambda};
  static const char* names[6] = {"theta0",     "theta1c",      "theta1s",
                                 "shaft_tilt", "lateral_tilt", "inflow_ratio"};
  for (int k = 0; k < nt; ++k)
    for (int i = 0; i < 6; ++i)
      if (r.trim_unknowns[k] == names[i]) z[nx + k] = *tv[i];
  return response::coupled_system(*a.blade, *problem.vehicle, r.time, z, r.trim, false).trim_dy;
}

}  // namespace rotoropt::sensitivity
