#include "rotoropt/sensitivity/condition_points.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <chrono>
#include <stdexcept>

#include "rotoropt/core/errors.hpp"
#include "rotoropt/core/parallel.hpp"
#include "rotoropt/sensitivity/functions.hpp"

namespace rotoropt::sensitivity {

namespace {
using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

// task(i) at every condition; an error names its condition (several conditions only).
template <class F>
void at_conditions(const ConditionProblems& p, int threads, F&& task) {
  for_each_task(p.conditions.size(), threads, [&](std::size_t i) {
    if (!p.named()) return task(i);
    const std::string& name = p.conditions[i].name;
    try {
      task(i);
    } catch (const ConvergenceError& e) {
      throw ConvergenceError(fmt::format("condition {}: {}", name, e.what()));
    } catch (const InputError& e) {
      throw InputError(fmt::format("{} (condition {})", e.what(), name));
    }
  });
}
}  // namespace

ConditionProblems make_condition_problems(const input::CaseInput& c) {
  ConditionProblems out;
  out.objective = c.optimization.objective;
  for (std::size_t i = 0; i < input::condition_count(c); ++i) {
    const input::CaseInput ci = input::condition_case(c, i);
    out.conditions.push_back(
        {ci.condition, c.conditions.empty() ? 1.0 : c.conditions[i].weight, pipeline::make_problem(ci)});
  }
  return out;
}

std::string condition_function_name(const ConditionProblems& p, int condition, const FunctionId& id) {
  if (condition < 0) return "objective";
  const std::string name = function_name(id);
  return p.named() ? name + "@" + p.conditions[static_cast<std::size_t>(condition)].name : name;
}

ConditionPoints::ConditionPoints(const ConditionProblems& problems, const section::DesignSpace& space,
                                 const Eigen::VectorXd& x, bool stability, int threads, bool keep_tangent)
    : problems_(&problems), space_(&space), x_(x), threads_(threads), points_(problems.conditions.size()) {
  if (problems.conditions.empty()) throw std::invalid_argument("ConditionPoints: no condition");
  const Clock::time_point start = Clock::now();
  at_conditions(problems, threads_, [&](std::size_t i) {
    points_[i].emplace(problems.conditions[i].problem, space, x, stability, nullptr, keep_tangent);
  });
  if (problems.named()) timing_.emplace_back("analysis", seconds_since(start));
}

std::vector<ConditionFunction> ConditionPoints::function_ids(const std::vector<std::string>& names) const {
  const ConditionProblems& p = *problems_;
  std::vector<ConditionFunction> out;
  if (!p.named()) {
    for (const FunctionId& id : points_[0]->function_ids(names))
      out.push_back({id.kind == FunctionKind::objective ? -1 : 0, id, function_name(id)});
    return out;
  }
  if (names.empty()) {
    out.push_back({-1, FunctionId{}, "objective"});
    for (std::size_t i = 0; i < size(); ++i)
      for (const FunctionId& id : points_[i]->function_ids({}))
        out.push_back({static_cast<int>(i), id, condition_function_name(p, static_cast<int>(i), id)});
    return out;
  }
  std::vector<std::string> conditions;
  for (const auto& c : p.conditions) conditions.push_back(c.name);
  for (std::size_t k = 0; k < names.size(); ++k) {
    const std::string& name = names[k];
    if (std::find(names.begin(), names.begin() + static_cast<std::ptrdiff_t>(k), name) !=
        names.begin() + static_cast<std::ptrdiff_t>(k))
      throw InputError(fmt::format("sensitivity: --functions: '{}' is named twice", name));
    if (name == "objective") {
      out.push_back({-1, FunctionId{}, name});
      continue;
    }
    const std::size_t at = name.rfind('@');
    if (at == std::string::npos)
      throw InputError(fmt::format(
          "sensitivity: --functions: '{}' needs its flight condition, '{}@<condition>' (conditions: {})",
          name, name, fmt::join(conditions, ", ")));
    const std::string cond = name.substr(at + 1);
    const auto it = std::find(conditions.begin(), conditions.end(), cond);
    if (it == conditions.end())
      throw InputError(
          fmt::format("sensitivity: --functions: '{}': no flight condition '{}' (conditions: {})", name, cond,
                      fmt::join(conditions, ", ")));
    const int i = static_cast<int>(it - conditions.begin());
    const std::vector<FunctionId> id =
        points_[static_cast<std::size_t>(i)]->function_ids({name.substr(0, at)});
    out.push_back({i, id.front(), name});
  }
  return out;
}

double ConditionPoints::objective(int* worst) const {
  const ConditionProblems& p = *problems_;
  double sum = 0.0, weights = 0.0, largest = -1.0;
  int arg = -1;
  for (std::size_t i = 0; i < size(); ++i) {
    const double w = p.conditions[i].weight, J = points_[i]->analysis().hub->objective;
    sum += w * J, weights += w;
    if (w > 0.0 && J > largest) largest = J, arg = static_cast<int>(i);
  }
  if (worst) *worst = arg;
  if (p.objective == input::ConditionObjective::worst) return largest;
  return sum / weights;
}

Eigen::VectorXd ConditionPoints::values(const std::vector<ConditionFunction>& ids) const {
  Eigen::VectorXd v(static_cast<Eigen::Index>(ids.size()));
  for (std::size_t k = 0; k < ids.size(); ++k) {
    const ConditionFunction& f = ids[k];
    v[static_cast<Eigen::Index>(k)] =
        f.condition < 0 && problems_->named()
            ? objective()
            : points_[static_cast<std::size_t>(std::max(f.condition, 0))]->values({f.id})[0];
  }
  return v;
}

Gradients ConditionPoints::gradients(const std::vector<ConditionFunction>& ids, Method method,
                                     const GradientOptions& options) {
  const ConditionProblems& p = *problems_;
  const Eigen::Index n = space_->size(), nf = static_cast<Eigen::Index>(ids.size());
  if (!p.named()) {
    std::vector<FunctionId> plain;
    for (const auto& f : ids) plain.push_back(f.id);
    return points_[0]->gradients(plain, method, options);
  }
  // Each condition's functions: its own, and its objective where the combined one needs it.
  const Clock::time_point start = Clock::now();
  int worst = -1;
  objective(&worst);
  const bool combined = std::any_of(ids.begin(), ids.end(), [](const auto& f) { return f.condition < 0; });
  std::vector<std::vector<FunctionId>> local(size());
  std::vector<double> share(size(), 0.0);  // of condition i's objective in the combined one
  double weights = 0.0;
  for (const auto& c : p.conditions) weights += c.weight;
  for (std::size_t i = 0; i < size(); ++i) {
    if (combined)
      share[i] = p.objective == input::ConditionObjective::weighted
                     ? p.conditions[i].weight / weights
                     : (static_cast<int>(i) == worst ? 1.0 : 0.0);
    if (share[i] > 0.0) local[i].push_back(FunctionId{});
    for (const auto& f : ids)
      if (f.condition == static_cast<int>(i) &&
          std::find(local[i].begin(), local[i].end(), f.id) == local[i].end())
        local[i].push_back(f.id);
  }
  std::vector<Gradients> g(size());
  at_conditions(p, threads_, [&](std::size_t i) {
    if (!local[i].empty()) g[i] = points_[i]->gradients(local[i], method, options);
  });
  Gradients out;
  out.gradient = Eigen::MatrixXd::Zero(nf, n);
  std::vector<std::string> reasons;
  bool first = true;
  for (std::size_t i = 0; i < size(); ++i) {
    if (local[i].empty()) continue;
    if (first) out.method = g[i].method, first = false;
    if (!g[i].method_reason.empty()) reasons.push_back(p.conditions[i].name + ": " + g[i].method_reason);
    out.analyses += g[i].analyses;
    auto row_of = [&](const FunctionId& id) {
      return g[i].gradient.row(std::find(local[i].begin(), local[i].end(), id) - local[i].begin());
    };
    // Summed in condition order, whatever the thread count.
    for (Eigen::Index k = 0; k < nf; ++k) {
      const ConditionFunction& f = ids[static_cast<std::size_t>(k)];
      if (f.condition == static_cast<int>(i))
        out.gradient.row(k) = row_of(f.id);
      else if (f.condition < 0 && share[i] > 0.0)
        out.gradient.row(k) += share[i] * row_of(FunctionId{});
    }
  }
  out.method_reason = fmt::format("{}", fmt::join(reasons, "; "));
  timing_.emplace_back("sensitivity", seconds_since(start));
  return out;
}

Timing ConditionPoints::take_timing() {
  if (!problems_->named()) return points_[0]->take_timing();
  // The concurrent phases' wall times, each condition's stages by name, then their total.
  Timing out = std::move(timing_);
  timing_.clear();
  Timing stages;
  for (std::size_t i = 0; i < size(); ++i)
    for (const auto& [stage, seconds] : points_[i]->take_timing())
      if (stage != "total") stages.emplace_back(stage + "@" + problems_->conditions[i].name, seconds);
  out = with_total(std::move(out));
  const bool total = !out.empty() && out.back().first == "total";
  out.insert(out.end() - (total ? 1 : 0), stages.begin(), stages.end());
  return out;
}

}  // namespace rotoropt::sensitivity
