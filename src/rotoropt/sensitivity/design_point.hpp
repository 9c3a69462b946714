// A design point in the manner of OpenMDAO's compute / compute_partials (docs/sensitivity.md,
// "The design-point evaluator"): it owns the map x → D of a DesignSpace and the analysis at x, run once
// at construction (with the factorized tangent kept for the gradients, and the stability stage if
// asked for); the function values are read from that analysis (values), and the gradients with
// respect to the free variables are computed about that same analysis by a chosen method (gradients):
// direct (Eq. 8), adjoint, auto (choose_method), or finite differences whose perturbed points are
// themselves design points warm-started from this one. Every stage's wall time is recorded here, in
// the order the work was done: "analysis", then each gradient computation's stages ("sensitivity.*")
// and "sensitivity" (take_timing).
//
// The point keeps references to the problem and the space it was made from: they must outlive it.
#pragma once

#include <Eigen/Core>
#include <string>
#include <utility>
#include <vector>

#include "rotoropt/pipeline/analysis.hpp"
#include "rotoropt/section/design_space.hpp"
#include "rotoropt/sensitivity/function_id.hpp"
#include "rotoropt/sensitivity/sensitivity.hpp"

namespace rotoropt::sensitivity {

using Timing = std::vector<std::pair<std::string, double>>;

// `timing` with "total" (its "analysis" and "sensitivity" stages summed) appended if it has a
// "sensitivity" stage: the form of DesignPoint::take_timing and ConditionPoints::take_timing.
Timing with_total(Timing timing);

struct GradientOptions {
  // Finite differences: the step of free variable i is fd_step × scale_i (DesignSpace::scale), and the
  // Newton tolerance of the perturbed analyses at most fd_tolerance (finite_difference.hpp).
  double fd_step = 1e-4;
  double fd_tolerance = 1e-12;
};

struct Gradients {
  Method method = Method::direct;  // the method used (auto resolved to direct or adjoint)
  std::string method_reason;       // auto: why (the cost model's estimates)
  Eigen::MatrixXd gradient;        // functions × free variables
  int analyses = 0;                // the finite differences' analyses (0 for direct and adjoint)
};

class DesignPoint {
 public:
  // The analysis at free values x (space.full_design(x)): with the stability stage if `stability`, the
  // tangent kept if `keep_tangent` (needed for every gradient method), warm-started from `warm` if
  // given. Throws as pipeline::run (InputError, ConvergenceError) and std::invalid_argument for an x of
  // the wrong size.
  DesignPoint(const pipeline::Problem& problem, const section::DesignSpace& space, const Eigen::VectorXd& x,
              bool stability, const pipeline::WarmStart* warm = nullptr, bool keep_tangent = true);

  const pipeline::Problem& problem() const { return *problem_; }
  const section::DesignSpace& space() const { return *space_; }
  const Eigen::VectorXd& x() const { return x_; }
  const pipeline::Analysis& analysis() const { return analysis_; }
  double analysis_seconds() const { return analysis_s_; }

  // The ids of the named functions (empty: every function the analysis has, in function_values
  // order). InputError for a name given twice or one this analysis does not have (the message lists
  // those it would have with the stability stage).
  std::vector<FunctionId> function_ids(const std::vector<std::string>& names) const;
  // The values of `ids` at x; ConvergenceError for one the analysis lacks.
  Eigen::VectorXd values(const std::vector<FunctionId>& ids) const;
  // d(ids)/dx about this analysis. std::invalid_argument if the analysis kept no tangent or lacks the
  // stability stage a root needs.
  Gradients gradients(const std::vector<FunctionId>& ids, Method method, const GradientOptions& options = {});

  // The stages timed since the point was made or since the last call, then "total" (their analysis
  // and sensitivity time) if a gradient was computed in that span; the log is emptied.
  Timing take_timing();

  // The analysis, moved out (the point is not used afterwards).
  pipeline::Analysis release_analysis() && { return std::move(analysis_); }

 private:
  const pipeline::Problem* problem_;
  const section::DesignSpace* space_;
  Eigen::VectorXd x_;
  pipeline::Analysis analysis_;
  double analysis_s_ = 0.0;
  Timing timing_;
};

}  // namespace rotoropt::sensitivity
