// Continuation of the propulsive trim in the advance ratio (docs/model.md, "Trim envelope"): from a
// converged trim at μ_start toward μ_target along the solution branch of R(z, μ) = 0 (coupled
// response and trim, docs/model.md §4-5), by pseudo-arclength continuation, so that a turning point
// (fold) in μ, where the tangent K_t = ∂R/∂z is singular and the branch turns back, is passed and
// located instead of stalling Newton's method.
//   predictor  y = y_k + Δs t_k,  t_k = (ż, μ̇) unit, [K_t  R_μ] t_k = 0, t_kᵀ t_{k-1} > 0;
//   corrector  R(z, μ) = 0,  t_kᵀ (y − y_pred) = 0   (Newton with the exact K_t, R_μ by central
//   differences).
// Bounded: at most kMaxContinuationSteps predictor steps.
#pragma once

#include <string>
#include <vector>

#include "rotoropt/response/modal_residual.hpp"
#include "rotoropt/response/periodic_response.hpp"

namespace rotoropt::pipeline {

inline constexpr int kMaxContinuationSteps = 60;
// The analysis starts a continuation here when a propulsive trim at a higher μ fails directly.
inline constexpr double kContinuationStart = 0.3;

struct TrimBranchPoint {
  double mu = 0.0;
  response::TrimVariables trim;
  double flight_mu = 0.0;  // μ / cos α_s: flight speed / ΩR (the drag's μ_V)
  Eigen::MatrixXd nodes;   // the response there (modes × time nodes), a warm start
};

struct TrimContinuation {
  std::vector<TrimBranchPoint> branch;  // converged points in arclength order, from μ_start
  bool reached = false;                 // the branch reached μ_target
  Eigen::MatrixXd nodes;                // the response at μ_target, when reached (a warm start)
  response::TrimVariables trim;         // and its trim
  bool fold = false;                    // the branch turned back in μ before μ_target
  double mu_limit = 0.0;                // the largest μ on the branch (at the fold, interpolated)
  TrimBranchPoint at_limit;             // the branch point nearest the limit
  std::string reason;                   // why the continuation stopped (when not reached)
};

// Propulsive trim only. Throws ConvergenceError if the trim at μ_start itself does not converge.
TrimContinuation continue_propulsive_trim(const response::BladeModel& model,
                                          const response::VehicleModel& vehicle,
                                          const response::TrimVariables& initial,
                                          const response::ResponseSettings& settings, double mu_start,
                                          double mu_target);

}  // namespace rotoropt::pipeline
