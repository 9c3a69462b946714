// The optimizer stage's small interface to well-kept nonlinear-programming libraries:
//   minimize f(x) subject to g(x) ≤ 0 and lower ≤ x ≤ upper,
// by NLopt's SLSQP (Kraft's sequential least squares QP, the default) or CCSAQ (Svanberg's conservative
// convex separable approximations, the MMA family), or by IPOPT (interior point, limited-memory
// Hessian). No optimizer is written here: this layer only adapts the problem, keeps a cache of the
// evaluations by design vector (objective, constraints and gradients at one point cost one
// evaluation), tracks the best feasible point itself (NLopt 2.7 can report success at an infeasible
// point, and its round-off stops lose the best point), and reports each iteration.
#pragma once

#include <Eigen/Core>
#include <functional>
#include <string>
#include <vector>

namespace rotoropt::optimize {

enum class Algorithm { slsqp, ccsaq, ipopt };
// "slsqp", "ccsaq", "ipopt"; std::invalid_argument otherwise.
Algorithm parse_algorithm(const std::string& name);
std::string algorithm_name(Algorithm a);
// InputError, one line, if the optimizer cannot run on this installation (IPOPT's module,
// ipopt_plugin.hpp, missing): checked before a run starts, so that nothing is written.
void require_available(Algorithm a);

// f, g (and, when asked, their gradients) at one point. ok = false: the point could not be evaluated
// (for the rotor, an analysis without trim); `failure` says why. The optimizer then backs off.
struct Evaluation {
  bool ok = true;
  std::string failure;
  double f = 0.0;
  Eigen::VectorXd g;   // constraints
  Eigen::VectorXd df;  // ∂f/∂x
  Eigen::MatrixXd dg;  // ∂g/∂x, constraints × variables
  bool has_gradients = false;
};

struct Problem {
  Eigen::VectorXd x0, lower, upper;  // bounds may be ±infinity
  int constraints = 0;
  std::function<Evaluation(const Eigen::VectorXd& x, bool gradients)> evaluate;
};

// One line of the iteration log.
struct Iteration {
  int iteration = 0;
  double f = 0.0;
  double max_constraint = 0.0;  // max_i g_i (≤ 0: feasible)
  std::vector<int> active;      // constraints with g_i > −active_tolerance
  double step = 0.0;            // ‖x − x_previous‖∞
  int evaluations = 0;          // distinct points evaluated so far
  Eigen::VectorXd x;
  // "" for the optimizer's own iterates; "restoration" for a step of the final restoration; "kept" for
  // the reported point when the optimizer had not made it an iterate (a line-search point).
  std::string phase;
};

struct Settings {
  Algorithm algorithm = Algorithm::slsqp;
  int max_iterations = 50;
  double ftol_rel = 1e-3;          // stop when J changes by less than 0.1 % ...
  double ftol_abs = 1e-6;          // ... or by less than 1e-6
  double feasibility = 1e-6;       // g_i ≤ feasibility counts as satisfied
  double active_tolerance = 1e-3;  // g_i > −active_tolerance counts as active
  // The final restoration (docs/optimization.md): a point with feasibility < max g ≤ restoration_limit
  // and a lower f than every point within the tolerance is projected onto the linearised constraints
  // (minimum-norm Gauss-Newton steps, the bounds kept) by at most restoration_steps steps, each aiming
  // at g_i = −restoration_aim · feasibility for every constraint above that. Off by default (0 steps);
  // the rotor optimization turns it on for every optimizer alike.
  double restoration_limit = 1e-2;
  int restoration_steps = 0;
  double restoration_aim = 0.1;
  // How a constraint and its value are named in messages (default "g[i] = value").
  std::function<std::string(int i, double g)> describe_constraint;
  std::function<void(const Iteration&)> on_iteration;
  std::function<void(const std::string&)> on_message;  // back-off and failure notes
};

enum class Status { converged, iteration_limit, infeasible, failed };
std::string status_name(Status s);

struct Result {
  Status status = Status::failed;
  std::string message;  // the library's own termination reason
  Eigen::VectorXd x;    // the best feasible point (or the least infeasible one)
  double f = 0.0;
  Eigen::VectorXd g;
  int iterations = 0;   // the optimizer's own (restoration steps not included)
  int evaluations = 0;  // distinct points
  int gradient_evaluations = 0;
  int failed_evaluations = 0;
  // The reported point: the lowest f of every point evaluated (iterates, line-search points and
  // restoration steps) with max g ≤ feasibility, else the least infeasible one.
  bool feasible = false;    // max g ≤ feasibility there
  int kept_iteration = -1;  // its line in the iteration log
  std::string kept_phase;   // Iteration::phase of that line
  std::string kept_reason;  // in words, with the largest constraint there
  int kept_worst = -1;      // index of the largest g there (−1: no constraints)
  int restoration_iterations = 0;
  std::vector<std::string> restoration;  // what each restoration did, or why it could not
};

// std::invalid_argument for inconsistent sizes, x0 outside the bounds or lower > upper.
Result minimize(const Problem& problem, const Settings& settings);

}  // namespace rotoropt::optimize
