// Design sensitivities of every function of the analysis (docs/sensitivity.md), by the paper's direct
// analytical method (Eq. 7-15, 20-21) or by whole-analysis finite differences, for the optimizer and
// for `rotoropt sensitivity`. One call returns every requested function's value and its gradient with
// respect to the free design variables of a DesignSpace, and the time spent in each stage. The direct
// method and the analysis share one solution (its factorized tangent, Eq. 8).
//
// Functions (stable names, functions.hpp): objective (Eq. 22); Fx4, Fy4, Fz4, Mx4, My4, Mz4 (4/rev hub
// load amplitudes); alpha_<label>, omega_stab_<label> (Floquet roots, per rev); omega_<label> (rotating
// frequencies of the response modes, per rev); autorotation (I/I_b, Eq. 6); theta0, theta1c, theta1s,
// shaft_tilt (trim, degrees).
#pragma once

#include <Eigen/Core>
#include <string>
#include <utility>
#include <vector>

#include "rotoropt/pipeline/analysis.hpp"
#include "rotoropt/section/design_space.hpp"
#include "rotoropt/sensitivity/function_id.hpp"

namespace rotoropt::sensitivity {

// direct: one back-substitution per variable (Eq. 8); adjoint: one transposed solve per function
// (adjoint.hpp); automatic: whichever of the two the cost model (choose_method) expects to be cheaper.
enum class Method { direct, adjoint, automatic, fd, fd_central };
// "direct", "adjoint", "auto", "fd", "fd-central"; std::invalid_argument otherwise.
Method parse_method(const std::string& name);
std::string method_name(Method m);

struct SensitivityOptions {
  Method method = Method::direct;
  // Functions to differentiate (names as above); empty: all. An unknown name is bad input (InputError).
  // The Floquet stage (and its derivative) runs only if a Floquet root is asked for.
  std::vector<std::string> functions;
  // Finite differences: the step of free variable i is fd_step × scale_i (DesignSpace::scale, the
  // paper's CONMIN scale factors), each perturbed analysis warm-started from the baseline.
  double fd_step = 1e-4;
  // The Newton tolerance of the perturbed analyses of the finite differences (at most the case's;
  // finite_difference.hpp, kFiniteDifferenceTolerance).
  double fd_tolerance = 1e-12;
};

struct Sensitivity {
  std::string method;                         // the method used: "direct", "adjoint", "fd", "fd-central"
  std::string method_reason;                  // --method auto: why (the cost model's estimates)
  std::vector<std::string> design_variables;  // free variable names, e.g. "m_ns[3]"
  std::vector<std::string> functions;         // in the order of `values` and the rows of `gradient`
  Eigen::VectorXd values;
  Eigen::MatrixXd gradient;                              // functions × design variables
  std::vector<std::pair<std::string, double>> timing_s;  // stage name → wall seconds
  int analyses = 0;                                      // whole analyses run (1 for direct)
  pipeline::Analysis analysis;                           // the baseline analysis at x

  // Row of function `name`; std::out_of_range if it was not computed.
  int index_of(const std::string& name) const;
};

// The cheaper of direct and adjoint for these functions and `variables` free variables, by the cost
// model of docs/performance.md (in units of one analysis); `reason` says what it estimated.
Method choose_method(const std::vector<FunctionId>& functions, int variables, std::string& reason);
Method choose_method(const std::vector<std::string>& functions, int variables, std::string& reason);

// Values and gradients at free values x (space.full_design(x)): a thin wrapper over the design-point
// evaluator (design_point.hpp), one DesignPoint and its gradients. Throws as pipeline::run (InputError,
// ConvergenceError), InputError for a function named twice or unknown, and std::invalid_argument for an
// x of the wrong size.
Sensitivity evaluate(const pipeline::Problem& problem, const section::DesignSpace& space,
                     const Eigen::VectorXd& x, const SensitivityOptions& options);

}  // namespace rotoropt::sensitivity
