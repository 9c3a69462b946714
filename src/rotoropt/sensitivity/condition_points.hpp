// One design at every flight condition of a case (docs/optimization.md, "Several flight conditions"):
// a DesignPoint per condition, analysed and differentiated concurrently (core/parallel.hpp), with
// the functions named per condition, `<function>@<condition>` (alpha_2L@hover, objective@cruise), and
// `objective` the combined one:
//   weighted   J = Σ w_i J_i / Σ w_i
//   worst      J = max over the conditions with w_i > 0 of J_i (its gradient that of the largest J_i,
//              the first on a tie: a subgradient; the optimizer uses a bound variable instead).
// A case without [[flight_conditions]] is one condition without a name, and its function names stay
// those of sensitivity::FunctionId. Each condition's work is that of its own DesignPoint, so the
// values and gradients do not depend on the thread count, bit for bit.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "rotoropt/input/case_input.hpp"
#include "rotoropt/pipeline/analysis.hpp"
#include "rotoropt/section/design_space.hpp"
#include "rotoropt/sensitivity/design_point.hpp"
#include "rotoropt/sensitivity/function_id.hpp"

namespace rotoropt::sensitivity {

struct ConditionProblem {
  std::string name;  // empty for a single-condition case
  double weight = 1.0;
  pipeline::Problem problem;
};

struct ConditionProblems {
  std::vector<ConditionProblem> conditions;
  input::ConditionObjective objective = input::ConditionObjective::weighted;
  // True with [[flight_conditions]]: names carry "@<condition>".
  bool named() const { return !conditions.empty() && !conditions.front().name.empty(); }
};
ConditionProblems make_condition_problems(const input::CaseInput& c);

// A function of the design over the conditions: one condition's function, or the combined objective.
struct ConditionFunction {
  int condition = -1;  // -1: the combined objective
  FunctionId id;       // at that condition (objective for the combined one)
  std::string name;    // "alpha_2L@hover", "objective"
};

// The name of function `id` at condition i ("alpha_2L@hover"; without conditions, the plain name).
std::string condition_function_name(const ConditionProblems& p, int condition, const FunctionId& id);

class ConditionPoints {
 public:
  // Every condition's DesignPoint at free values x (as DesignPoint's constructor), on at most
  // `threads` threads (0: the machine's cores). An error at a condition names it.
  ConditionPoints(const ConditionProblems& problems, const section::DesignSpace& space,
                  const Eigen::VectorXd& x, bool stability, int threads, bool keep_tangent = true);

  const ConditionProblems& problems() const { return *problems_; }
  std::size_t size() const { return points_.size(); }
  const DesignPoint& point(std::size_t i) const { return *points_[i]; }
  DesignPoint& point(std::size_t i) { return *points_[i]; }
  const Eigen::VectorXd& x() const { return x_; }

  // The functions named (empty: the combined objective, then every condition's functions with their
  // condition's name); InputError for an unknown name, a condition not in the case, or a name
  // given twice. A multi-condition name without "@<condition>" other than "objective" is refused.
  std::vector<ConditionFunction> function_ids(const std::vector<std::string>& names) const;
  Eigen::VectorXd values(const std::vector<ConditionFunction>& ids) const;
  // The combined objective's value (weighted or worst), and the index of its largest J_i for "worst".
  double objective(int* worst = nullptr) const;
  Gradients gradients(const std::vector<ConditionFunction>& ids, Method method,
                      const GradientOptions& options = {});

  // Single condition: the DesignPoint's timing. Several: "analysis" and "sensitivity", the wall time of
  // the concurrent phases, and each condition's stages as "<stage>@<condition>"; then "total".
  Timing take_timing();

 private:
  const ConditionProblems* problems_;
  const section::DesignSpace* space_;
  Eigen::VectorXd x_;
  int threads_ = 1;
  std::vector<std::optional<DesignPoint>> points_;
  Timing timing_;
};

}  // namespace rotoropt::sensitivity
