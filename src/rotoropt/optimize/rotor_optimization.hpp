// The paper's optimization problem (docs/model.md §9, docs/optimization.md) on the optimizer layer
// (nlp.hpp): minimise J (Eq. 22) over the free design variables of a case, subject to the behaviour
// constraints of its [optimization] table and to the side constraints of [design_variables].
//
// Scaling (docs/optimization.md): the optimizer sees x̃ = (x − l)/(u − l) ∈ [0, 1], the objective J/J₀
// (J₀ at the initial design), and constraints g ≤ 0 of order one:
//   stability (Eq. 1)     g = (α_k + ε_k) / 0.01          (α per rev: 0.01/rev a unit)
//   frequency (Eq. 3-4)   g = (ω_L − ω)/ω_L,  g = (ω − ω_U)/ω_U
//   autorotation (Eq. 6)  g = (R_A − I/I_b)/R_A,
// each with 1e-6 added, so that the optimum lies strictly inside the bounds as given.
// Every point is one analysis (cold-started, so that a replayed run is bit-identical) and, when the
// optimizer asks for gradients, one sensitivity about that same analysis.
#pragma once

#include <Eigen/Core>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "rotoropt/optimize/nlp.hpp"
#include "rotoropt/pipeline/analysis.hpp"
#include "rotoropt/section/design_space.hpp"
#include "rotoropt/sensitivity/condition_points.hpp"
#include "rotoropt/sensitivity/sensitivity.hpp"

namespace rotoropt::optimize {

// The optimizer sees g + kInnerMargin ≤ 0: its solutions end within round-off of the bound, and the
// margin keeps the optimum strictly inside, so that re-analysing optimum.toml satisfies g ≤ 0.
inline constexpr double kInnerMargin = 1e-6;
// A point is within the feasibility tolerance when every scaled constraint as given is at most
// `tolerance`: max_i g_i ≤ kInnerMargin + tolerance in the optimizer's terms (docs/optimization.md).
inline bool within_tolerance(double max_g, double tolerance) {
  return max_g <= kInnerMargin + tolerance;
}

struct BehaviourConstraint {
  std::string name;      // e.g. "alpha_1L + 0.01 <= 0", "omega_1F >= 1.08"
  std::string function;  // the sensitivity stage's function name
  double bound = 0.0;    // f ≤ bound (upper) or f ≥ bound (lower)
  bool upper = true;
  double scale = 1.0;  // g = ±(f − bound)/scale
};

// The constraints of c.optimization, checked against the baseline analysis (with stability if any
// root is constrained): a root the Floquet stage does not identify, or a mode the response basis does
// not have, is an InputError naming the case's key.
std::vector<BehaviourConstraint> behaviour_constraints(const input::CaseInput& c,
                                                       const pipeline::Analysis& baseline);
// Over flight conditions (docs/optimization.md, "Several flight conditions"): each stability entry at
// its conditions (every one unless it names some), roots = "all" expanded to the roots of each
// condition's baseline, functions named <function>@<condition>; a root constrained twice at a
// condition keeps the larger margin. The frequencies and I/I_b do not depend on the flight condition:
// they are read at the first. `baseline` must have run the stability stage if any root is constrained.
std::vector<BehaviourConstraint> behaviour_constraints(const input::CaseInput& c,
                                                       const sensitivity::ConditionPoints& baseline);

// One point as the optimizer saw it, for the recorder and for a replay.
struct PointRecord {
  Eigen::VectorXd x;  // free design values (not scaled)
  bool ok = true;
  std::string failure;
  std::vector<std::string> functions;  // objective, then each constraint's function
  Eigen::VectorXd values;
  Eigen::MatrixXd gradient;  // functions × free variables, or 0×0
  std::vector<std::pair<std::string, double>> timing_s;
  // The monitored behaviour parameters (RotorOptimizationResult::monitored) at x, values only. Not
  // recorded: a replayed point has none.
  std::map<std::string, double> monitored;
};

struct RotorOptimizationOptions {
  Algorithm algorithm = Algorithm::slsqp;
  sensitivity::Method method = sensitivity::Method::automatic;
  int max_iterations = 30;
  double ftol_rel = 1e-3, ftol_abs = 1e-6;
  // On each scaled constraint as given, (f − bound)/scale ≤ feasibility_tolerance (docs/optimization.md).
  double feasibility_tolerance = 1e-5;
  // After the baseline analysis and the checks of the constraints against it, before the first point:
  // the caller creates its output here, so that a refused run has written nothing.
  std::function<void()> on_ready;
  std::function<void(const struct IterationLog&)> on_iteration;
  std::function<void(const std::string&)> on_message;
  std::function<void(const PointRecord&)> on_point;  // after each new analysis or sensitivity
  // A recorded point with the same x (and gradients if asked for) instead of computing it, or nothing.
  std::function<std::optional<PointRecord>(const Eigen::VectorXd& x, bool gradients)> replay;
  // Tests: the scaled problem exactly as the optimizer sees it, before it starts.
  std::function<void(const Problem&)> before_minimize;
  int threads = 0;  // flight conditions analysed at once (0: the machine's cores)
  // The optimizer's starting iterate (free values within their bounds; InputError otherwise), for a
  // multi-start. The problem stays the case's: J₀, the constraints' checks and the variable scaling
  // are the initial design's; only the first iterate moves. Nothing: the initial design.
  std::optional<Eigen::VectorXd> start;
};

// The checks of a start (RotorOptimizationOptions::start): as many values as free variables, each
// finite and within its bounds; InputError naming `what` and the variable otherwise.
void check_start(const section::DesignSpace& space, const Eigen::VectorXd& start, const std::string& what);

// A root found unstable (α > 0) when every root is analysed at every condition at the optimum.
struct UnstableRoot {
  std::string label, condition;  // condition empty for a single-condition case
  double alpha = 0.0, omega = 0.0;
  std::string constraint;  // the constraint on it, or empty: not constrained
};

// One condition's 4/rev hub loads and J at both ends (several conditions).
struct ConditionLoads {
  std::string name;
  double weight = 1.0;
  double objective0 = 0.0, objective = 0.0;
  Eigen::Matrix<double, 6, 1> loads0, loads;
};

struct IterationLog {
  Iteration it;                     // scaled f and g, as the optimizer saw them
  double objective = 0.0;           // J
  std::vector<std::string> active;  // names of the active constraints
  double elapsed_s = 0.0;
  std::map<std::string, double> values;  // every function at the iterate
  int analyses = 0, sensitivities = 0;   // so far (RotorOptimizationResult's counts)
};

struct RotorOptimizationResult {
  Result nlp;
  std::vector<BehaviourConstraint> constraints;
  std::vector<std::string> functions;
  // The paper's behaviour parameters (ω and α of 1L, 1F, 1T, and I/I_b, as in its Tables 3-5) that no
  // constraint uses, followed at every point as values only (no gradients), so that the history of an
  // unconstrained case shows them too, as the paper's Table 3 does.
  std::vector<std::string> monitored;
  std::map<std::string, double> monitored0, monitored1;  // at the initial design and at the optimum
  Eigen::VectorXd x0, x;                                 // initial and optimum free values
  Eigen::VectorXd start;                                 // the optimizer's first iterate (x0 unless given)
  Eigen::VectorXd D;                                     // optimum full design
  Eigen::VectorXd values0, values;                       // functions at the initial design and at the optimum
  Eigen::Matrix<double, 6, 1> loads0, loads;             // 4/rev hub-load amplitudes F_x … M_z there
  std::vector<IterationLog> history;
  // The counts (docs/optimization.md, "Counts"): a record whose analysis was run for it is an analysis,
  // one with a gradient computed (or attempted) a sensitivity, one that failed a failed point; the
  // replayed ones (--resume) are included and also counted apart. `replayed` counts records.
  int analyses = 0, sensitivities = 0, failed_points = 0, perturbed_analyses = 0;
  int replayed = 0, replayed_analyses = 0, replayed_sensitivities = 0;
  double analysis_s = 0.0, sensitivity_s = 0.0, replayed_s = 0.0, total_s = 0.0;
  // The reported point (nlp.kept_*): the largest scaled violation of a constraint as given there
  // (negative: every constraint satisfied with that slack), and that constraint's name.
  double max_violation = 0.0;
  std::string worst_constraint;
  // Every root of every condition analysed at the optimum: the unstable ones, constrained or not.
  std::vector<UnstableRoot> unstable_roots;
  std::vector<ConditionLoads> conditions;  // several conditions: each one's loads and J
  bool worst_objective = false;            // min–max: the last variable of nlp.x is the bound t/(2 J0)
};

RotorOptimizationResult optimize_rotor(const pipeline::Problem& problem, const section::DesignSpace& space,
                                       const RotorOptimizationOptions& options);
// Over the flight conditions of `problems` (the objective weighted or worst, docs/optimization.md).
RotorOptimizationResult optimize_rotor(const sensitivity::ConditionProblems& problems,
                                       const section::DesignSpace& space,
                                       const RotorOptimizationOptions& options);

}  // namespace rotoropt::optimize
