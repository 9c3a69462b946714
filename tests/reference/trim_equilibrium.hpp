// The trim's equilibrium, written here independently of the solver (docs/model.md §5): the
// level-frame force and c.g. moment balance and Glauert's inflow equation, from the mean hub loads.
#pragma once

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "rotoropt/input/case_input.hpp"
#include "rotoropt/response/periodic_response.hpp"

namespace rotoropt::test {

// The largest residual of the balance, as a fraction of the weight. At a free-stream speed V
// (flight.flight_speed) the hub-plane μ = V cos α_s and the free-stream inflow V sin α_s.
inline double equilibrium_error(const input::CaseInput& c, const response::PeriodicResponse& r) {
  const double a = c.aero->cl_alpha, gamma = c.aero->lock_number, sigma = c.aero->solidity;
  const double as = r.trim.alpha_s, ps = r.trim.phi_s, h = c.trim->cg_below_hub;
  const double V = c.flight->flight_speed ? *c.flight->flight_speed : c.flight->advance_ratio / std::cos(as);
  const double mu = V * std::cos(as), lam_s = V * std::sin(as);
  const double Fc = gamma * c.rotor.blades / (3 * a);
  const double W = c.trim->CW_over_sigma * Fc;
  const auto& F = r.hub_mean;
  const Eigen::Matrix3d Rx = Eigen::AngleAxisd(-ps, Eigen::Vector3d::UnitX()).toRotationMatrix();
  const Eigen::Matrix3d Ry = Eigen::AngleAxisd(-as, Eigen::Vector3d::UnitY()).toRotationMatrix();
  const Eigen::Vector3d Fl = Ry * Rx * F.head<3>();
  const double drag = Fc / sigma * 0.5 * c.trim->fuselage_drag * V * V;
  const double lam = r.trim.lambda, CT = sigma * F[2] / Fc;
  double e = std::abs(Fl[0] + drag) / W;
  e = std::max(e, std::abs(Fl[1]) / W);
  e = std::max(e, std::abs(Fl[2] - W) / W);
  e = std::max(e, std::abs(F[3] - h * F[1]) / W);
  e = std::max(e, std::abs(F[4] + h * F[0]) / W);
  e = std::max(e, std::abs(lam - lam_s - CT / (2 * std::sqrt(mu * mu + lam * lam))));
  return e;
}

}  // namespace rotoropt::test
