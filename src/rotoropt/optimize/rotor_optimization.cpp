#include "rotoropt/optimize/rotor_optimization.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>

#include "rotoropt/core/errors.hpp"
#include "rotoropt/sensitivity/design_point.hpp"
#include "rotoropt/sensitivity/functions.hpp"

namespace rotoropt::optimize {

namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

constexpr double kStabilityUnit = 0.01;  // per rev: the stability constraints' scale

// "alpha_1L + 0.01 <= 0 by 3.0e-06 (alpha_1L = -0.00999997)": v, the scaled violation of the bound
// as given, positive when violated.
std::string describe(const BehaviourConstraint& b, double v) {
  const double f = b.upper ? b.bound + v * b.scale : b.bound - v * b.scale;
  return v > 0.0 ? fmt::format("{} by {:.2e} ({} = {:.8g})", b.name, v, b.function, f)
                 : fmt::format("{} with slack {:.2e} ({} = {:.8g})", b.name, -v, b.function, f);
}

bool has_stability(const std::vector<BehaviourConstraint>& cs) {
  return std::any_of(cs.begin(), cs.end(), [](const BehaviourConstraint& b) {
    return sensitivity::is_stability_function(b.function);
  });
}

}  // namespace

std::vector<BehaviourConstraint> behaviour_constraints(const input::CaseInput& c,
                                                       const pipeline::Analysis& a) {
  const input::OptimizationInput& o = c.optimization;
  std::vector<BehaviourConstraint> out;
  if (!o.stability.empty()) {
    if (!a.stability)
      throw std::invalid_argument("behaviour constraints: the baseline has no stability stage");
    for (const auto& s : o.stability) {
      // In multiblade coordinates with dynamic inflow, one constraint per multiblade root of the mode.
      const std::vector<std::string> roots = sensitivity::constrained_roots(a, s.label);
      if (roots.empty()) {
        std::string known;
        for (const auto& r : sensitivity::root_names(a)) known += (known.empty() ? "" : ", ") + r;
        throw InputError(
            fmt::format("{}: the Floquet stage has no root {} (its roots: {}; more with "
                        "analysis.stability_modes)",
                        s.at, s.label, known));
      }
      for (const std::string& r : roots)
        out.push_back({fmt::format("alpha_{} + {:g} <= 0", r, s.margin), "alpha_" + r, -s.margin, true,
                       kStabilityUnit});
    }
  }
  const auto& labels = a.blade->basis.labels;
  for (const auto& w : o.frequencies) {
    if (std::find(labels.begin(), labels.end(), w.label) == labels.end()) {
      std::string known;
      for (const auto& l : labels) known += (known.empty() ? "" : ", ") + l;
      throw InputError(
          fmt::format("{}: the response basis has no mode {} (its modes: {}; more with "
                      "analysis.modes)",
                      w.at, w.label, known));
    }
    out.push_back(
        {fmt::format("omega_{} >= {:g}", w.label, w.lower), "omega_" + w.label, w.lower, false, w.lower});
    out.push_back(
        {fmt::format("omega_{} <= {:g}", w.label, w.upper), "omega_" + w.label, w.upper, true, w.upper});
  }
  if (o.autorotation_minimum)
    out.push_back({fmt::format("autorotation >= {:g}", *o.autorotation_minimum), "autorotation",
                   *o.autorotation_minimum, false, *o.autorotation_minimum});
  return out;
}

std::vector<BehaviourConstraint> behaviour_constraints(const input::CaseInput& c,
                                                       const sensitivity::ConditionPoints& base) {
  const sensitivity::ConditionProblems& problems = base.problems();
  if (!problems.named()) return behaviour_constraints(c, base.point(0).analysis());
  const input::OptimizationInput& o = c.optimization;
  std::vector<BehaviourConstraint> out;
  for (const auto& s : o.stability) {
    for (std::size_t i = 0; i < base.size(); ++i) {
      const std::string& cond = problems.conditions[i].name;
      if (!s.conditions.empty() &&
          std::find(s.conditions.begin(), s.conditions.end(), cond) == s.conditions.end())
        continue;
      const pipeline::Analysis& a = base.point(i).analysis();
      if (!a.stability)
        throw std::invalid_argument("behaviour constraints: the baseline has no stability stage");
      std::vector<std::string> labels;
      if (s.label.empty())
        labels = sensitivity::root_names(a);
      else
        labels = sensitivity::constrained_roots(a, s.label);
      if (labels.empty()) {
        std::string known;
        for (const auto& r : sensitivity::root_names(a)) known += (known.empty() ? "" : ", ") + r;
        throw InputError(
            fmt::format("{}: the Floquet stage has no root {} at condition {} (its roots: {}; more with "
                        "analysis.stability_modes)",
                        s.at, s.label, cond, known));
      }
      for (const std::string& label : labels) {
        const std::string function = "alpha_" + label + "@" + cond;
        const auto same = std::find_if(out.begin(), out.end(),
                                       [&](const BehaviourConstraint& b) { return b.function == function; });
        BehaviourConstraint b{fmt::format("{} + {:g} <= 0", function, s.margin), function, -s.margin, true,
                              kStabilityUnit};
        if (same == out.end())
          out.push_back(b);
        else if (-s.margin < same->bound)
          *same = b;
      }
    }
  }
  // The structure's functions, read at the first condition.
  const std::string first = "@" + problems.conditions.front().name;
  const auto& labels = base.point(0).analysis().blade->basis.labels;
  for (const auto& w : o.frequencies) {
    if (std::find(labels.begin(), labels.end(), w.label) == labels.end()) {
      std::string known;
      for (const auto& l : labels) known += (known.empty() ? "" : ", ") + l;
      throw InputError(
          fmt::format("{}: the response basis has no mode {} (its modes: {}; more with analysis.modes)", w.at,
                      w.label, known));
    }
    out.push_back({fmt::format("omega_{} >= {:g}", w.label, w.lower), "omega_" + w.label + first, w.lower,
                   false, w.lower});
    out.push_back({fmt::format("omega_{} <= {:g}", w.label, w.upper), "omega_" + w.label + first, w.upper,
                   true, w.upper});
  }
  if (o.autorotation_minimum)
    out.push_back({fmt::format("autorotation >= {:g}", *o.autorotation_minimum), "autorotation" + first,
                   *o.autorotation_minimum, false, *o.autorotation_minimum});
  return out;
}

void check_start(const section::DesignSpace& space, const Eigen::VectorXd& start, const std::string& what) {
  const std::vector<std::string> names = space.names();
  const Eigen::VectorXd lo = space.lower(), hi = space.upper();
  if (start.size() != space.size())
    throw InputError(fmt::format("{}: expected {} values (one per free design variable), got {}", what,
                                 space.size(), start.size()));
  for (Eigen::Index j = 0; j < start.size(); ++j) {
    const std::string& name = names[static_cast<std::size_t>(j)];
    if (!std::isfinite(start[j]))
      throw InputError(fmt::format("{}: {}: expected a finite number, got {}", what, name, start[j]));
    if (!(start[j] >= lo[j] && start[j] <= hi[j]))
      throw InputError(
          fmt::format("{}: {} = {} is outside its bounds [{}, {}]", what, name, start[j], lo[j], hi[j]));
  }
}

RotorOptimizationResult optimize_rotor(const pipeline::Problem& problem, const section::DesignSpace& space,
                                       const RotorOptimizationOptions& opt) {
  sensitivity::ConditionProblems one;
  one.conditions.push_back({"", 1.0, problem});
  return optimize_rotor(one, space, opt);
}

RotorOptimizationResult optimize_rotor(const sensitivity::ConditionProblems& problems,
                                       const section::DesignSpace& space,
                                       const RotorOptimizationOptions& opt) {
  const Clock::time_point start = Clock::now();
  RotorOptimizationResult res;
  const input::CaseInput& c = problems.conditions.front().problem.input;
  const int nd = space.size();
  if (nd == 0) throw InputError(fmt::format("{}: [design_variables] leaves no variable free", c.path));
  const Eigen::VectorXd lo = space.lower(), hi = space.upper(), range = hi - lo;
  res.x0 = space.x0();
  if (opt.start) check_start(space, *opt.start, "start");
  res.start = opt.start ? *opt.start : res.x0;
  const bool named = problems.named();
  const bool worst = named && problems.objective == input::ConditionObjective::worst;
  res.worst_objective = worst;

  // The baseline: the constraints' functions are checked against it (labels), J₀ scales the objective.
  // With stability, for the constraints and for the monitored roots.
  sensitivity::ConditionPoints base(problems, space, res.x0, true, opt.threads);
  res.constraints = behaviour_constraints(c, base);
  res.functions = {"objective"};
  auto add_function = [&](const std::string& f) {
    if (std::find(res.functions.begin(), res.functions.end(), f) == res.functions.end())
      res.functions.push_back(f);
  };
  for (const auto& b : res.constraints) add_function(b.function);
  // Min–max: J_i ≤ t for each condition that weighs in the objective.
  std::vector<std::string> bounded;  // their objective@<condition>
  if (worst)
    for (const auto& cp : problems.conditions)
      if (cp.weight > 0.0) bounded.push_back("objective@" + cp.name), add_function(bounded.back());
  // The monitored behaviour parameters: those the baseline has and no constraint uses.
  auto value_at = [](const sensitivity::ConditionPoints& pts,
                     const sensitivity::ConditionFunction& f) -> std::optional<double> {
    if (f.condition < 0) return pts.objective();
    return sensitivity::value_of(pts.point(static_cast<std::size_t>(f.condition)).analysis(), f.id);
  };
  std::vector<std::string> candidates;
  if (!named) {
    candidates = {"omega_1L", "omega_1F", "omega_1T", "autorotation", "alpha_1L", "alpha_1F", "alpha_1T"};
  } else {
    // Each condition's J, and each root's damping where no constraint holds it.
    for (std::size_t i = 0; i < base.size(); ++i) {
      const std::string at = "@" + problems.conditions[i].name;
      candidates.push_back("objective" + at);
      for (const std::string& r : sensitivity::root_names(base.point(i).analysis()))
        candidates.push_back("alpha_" + r + at);
    }
  }
  for (const std::string& f : candidates) {
    if (std::find(res.functions.begin(), res.functions.end(), f) != res.functions.end()) continue;
    if (value_at(base, base.function_ids({f}).front())) res.monitored.push_back(f);
  }
  // The Floquet stage runs at every point if a constraint or a monitored parameter needs it.
  const bool stability =
      has_stability(res.constraints) ||
      std::any_of(res.monitored.begin(), res.monitored.end(), sensitivity::is_stability_function);
  const std::vector<sensitivity::ConditionFunction> monitored_ids = base.function_ids(res.monitored);
  auto monitored_of = [&](const sensitivity::ConditionPoints& pts) {
    std::map<std::string, double> out;
    for (std::size_t k = 0; k < res.monitored.size(); ++k)
      if (const std::optional<double> v = value_at(pts, monitored_ids[k])) out[res.monitored[k]] = *v;
    return out;
  };
  const int nf = static_cast<int>(res.functions.size()), mb = static_cast<int>(res.constraints.size());
  const int m = mb + static_cast<int>(bounded.size());
  auto row_of = [&](const std::string& f) {
    return static_cast<int>(std::find(res.functions.begin(), res.functions.end(), f) - res.functions.begin());
  };
  std::vector<int> row(m);
  for (int i = 0; i < mb; ++i) row[i] = row_of(res.constraints[i].function);
  for (int i = mb; i < m; ++i) row[i] = row_of(bounded[i - mb]);
  const double J0 = base.objective();
  if (!(J0 > 0.0)) throw ConvergenceError("optimization: the initial design has no 4/rev hub loads (J = 0)");
  auto constraint_name = [&](int i) { return i < mb ? res.constraints[i].name : bounded[i - mb] + " <= t"; };

  if (opt.on_ready) opt.on_ready();

  // The last point analysed, if it is the previous record's (or the baseline before any record): its
  // values or gradients are then computed about that same analysis.
  std::optional<sensitivity::ConditionPoints> last;
  const std::vector<sensitivity::ConditionFunction> function_ids = base.function_ids(res.functions);
  last.emplace(std::move(base));
  auto values_of = [&](const sensitivity::ConditionPoints& pts) {
    Eigen::VectorXd v(nf);
    for (int k = 0; k < nf; ++k) {
      const std::optional<double> f = value_at(pts, function_ids[k]);
      if (!f) throw ConvergenceError(fmt::format("optimization: no {} at this design", res.functions[k]));
      v[k] = *f;
    }
    return v;
  };
  // One record's counts, from its stages: "analysis" when its analysis was run for it, "sensitivity"
  // when its gradient was computed or attempted.
  auto count = [&](const PointRecord& p, bool replayed) {
    for (const auto& [stage, sec] : p.timing_s) {
      if (stage == "analysis") {
        ++res.analyses, res.analysis_s += sec;
        if (replayed) ++res.replayed_analyses, res.replayed_s += sec;
      } else if (stage == "sensitivity") {
        ++res.sensitivities, res.sensitivity_s += sec;
        if (replayed) ++res.replayed_sensitivities, res.replayed_s += sec;
      }
    }
    if (!p.ok) ++res.failed_points;
    if (replayed) ++res.replayed;
  };
  // The point's record: a replayed one, or a new analysis (and sensitivity) at x.
  auto compute = [&](const Eigen::VectorXd& x, bool gradients) -> PointRecord {
    if (opt.replay)
      if (std::optional<PointRecord> r = opt.replay(x, gradients)) {
        last.reset();
        count(*r, true);
        return *r;
      }
    PointRecord p;
    p.x = x;
    p.functions = res.functions;
    const Clock::time_point t0 = Clock::now();
    bool fresh = false, sensitivity_started = false;
    Clock::time_point t1 = t0;
    try {
      std::optional<sensitivity::ConditionPoints> point;
      if (last && last->x() == x) {
        point.swap(last);
      } else {
        last.reset();
        fresh = true;
        point.emplace(problems, space, x, stability, opt.threads);
      }
      p.values = values_of(*point);
      p.monitored = monitored_of(*point);
      if (gradients) {
        t1 = Clock::now();
        sensitivity_started = true;
        const sensitivity::Gradients g = point->gradients(function_ids, opt.method);
        res.perturbed_analyses += g.analyses;  // any finite-difference analyses
        p.gradient = g.gradient;
      }
      p.timing_s = point->take_timing();
      if (!gradients) last.swap(point);  // its gradients may be asked for next
    } catch (const ConvergenceError& e) {
      p.ok = false;
      p.failure = e.what();
      p.values.resize(0);
      p.gradient.resize(0, 0);
      p.monitored.clear();
      p.timing_s.clear();
      // The stages it ran, so that the failed record counts as the analysis or sensitivity it was.
      const double until_sensitivity =
          std::chrono::duration<double>((sensitivity_started ? t1 : Clock::now()) - t0).count();
      if (fresh) p.timing_s.emplace_back("analysis", until_sensitivity);
      if (sensitivity_started) p.timing_s.emplace_back("sensitivity", seconds_since(t1));
    }
    count(p, false);
    if (opt.on_point) opt.on_point(p);
    return p;
  };

  // Min–max: the last variable t̃ ∈ [0, 1] is the bound t = 2 J₀ t̃ on every J_i, and the objective.
  const int n = nd + (worst ? 1 : 0);
  Problem nlp;
  nlp.x0 = Eigen::VectorXd::Zero(n);
  for (int j = 0; j < nd; ++j) nlp.x0[j] = (res.start[j] - lo[j]) / range[j];
  if (worst) nlp.x0[nd] = 0.5;
  nlp.lower = Eigen::VectorXd::Zero(n);
  nlp.upper = Eigen::VectorXd::Ones(n);
  nlp.constraints = m;
  // Every function at each point evaluated (scaled x), for the iteration log.
  std::vector<std::pair<Eigen::VectorXd, std::map<std::string, double>>> seen;
  nlp.evaluate = [&](const Eigen::VectorXd& xs, bool gradients) {
    const Eigen::VectorXd x = (lo.array() + xs.head(nd).array().min(1.0).max(0.0) * range.array()).matrix();
    const PointRecord p = compute(x, gradients);
    Evaluation e;
    if (!p.ok) {
      e.ok = false;
      e.failure = p.failure;
      return e;
    }
    e.f = worst ? 2.0 * xs[nd] : p.values[0] / J0;
    e.g.resize(m);
    for (int i = 0; i < mb; ++i) {
      const BehaviourConstraint& b = res.constraints[i];
      e.g[i] = (b.upper ? p.values[row[i]] - b.bound : b.bound - p.values[row[i]]) / b.scale + kInnerMargin;
    }
    for (int i = mb; i < m; ++i) e.g[i] = p.values[row[i]] / J0 - 2.0 * xs[nd] + kInnerMargin;
    if (gradients) {
      // d/dx̃ = d/dx (u − l).
      const Eigen::MatrixXd G = p.gradient * range.asDiagonal();
      e.df = Eigen::VectorXd::Zero(n);
      if (worst)
        e.df[nd] = 2.0;
      else
        e.df.head(nd) = G.row(0).transpose() / J0;
      e.dg = Eigen::MatrixXd::Zero(m, n);
      for (int i = 0; i < mb; ++i) {
        const BehaviourConstraint& b = res.constraints[i];
        e.dg.row(i).head(nd) = (b.upper ? 1.0 : -1.0) / b.scale * G.row(row[i]);
      }
      for (int i = mb; i < m; ++i) {
        e.dg.row(i).head(nd) = G.row(row[i]) / J0;
        e.dg(i, nd) = -2.0;
      }
    }
    std::map<std::string, double> values;
    for (int k = 0; k < nf; ++k) values[res.functions[k]] = p.values[k];
    for (const auto& [f, v] : p.monitored) values[f] = v;
    seen.emplace_back(xs, std::move(values));
    return e;
  };

  Settings s;
  s.algorithm = opt.algorithm;
  s.max_iterations = opt.max_iterations;
  s.ftol_rel = opt.ftol_rel;
  s.ftol_abs = opt.ftol_abs / J0;  // J's absolute tolerance on J/J₀
  // The tolerance on each constraint as given: g − kInnerMargin ≤ feasibility_tolerance.
  s.feasibility = kInnerMargin + opt.feasibility_tolerance;
  s.restoration_steps = 4;  // the final restoration (docs/optimization.md)
  s.describe_constraint = [&](int i, double g) {
    const double v = g - kInnerMargin;
    if (i < mb) return describe(res.constraints[i], v);
    return fmt::format("{} <= t {} {:.2e} (scaled by J0)", bounded[i - mb], v > 0.0 ? "by" : "with slack",
                       std::abs(v));
  };
  s.on_message = opt.on_message;
  s.on_iteration = [&](const Iteration& it) {
    IterationLog log;
    log.it = it;
    log.objective = it.f * J0;
    for (int i : it.active) log.active.push_back(constraint_name(i));
    log.elapsed_s = seconds_since(start);
    for (auto p = seen.rbegin(); p != seen.rend(); ++p)
      if (p->first == it.x) {
        log.values = p->second;
        break;
      }
    log.analyses = res.analyses, log.sensitivities = res.sensitivities;
    if (opt.on_iteration) opt.on_iteration(log);
    res.history.push_back(std::move(log));
  };
  if (opt.before_minimize) opt.before_minimize(nlp);
  res.nlp = minimize(nlp, s);
  res.x = (lo.array() + res.nlp.x.head(nd).array().min(1.0).max(0.0) * range.array()).matrix();
  res.D = space.full_design(res.x);
  res.max_violation = res.nlp.g.size() > 0 ? res.nlp.g.maxCoeff() - kInnerMargin : 0.0;
  if (res.nlp.kept_worst >= 0) res.worst_constraint = constraint_name(res.nlp.kept_worst);
  // The functions at both ends, from their own analyses (the optimum re-checked, not taken from the
  // optimizer's last evaluation), with every root of every condition.
  const sensitivity::ConditionPoints p0(problems, space, res.x0, true, opt.threads, false);
  const sensitivity::ConditionPoints p1(problems, space, res.x, true, opt.threads, false);
  res.values0 = values_of(p0);
  res.values = values_of(p1);
  res.monitored0 = monitored_of(p0);
  res.monitored1 = monitored_of(p1);
  std::size_t main = 0;  // the loads reported first: the condition of the largest weight
  for (std::size_t i = 0; i < p1.size(); ++i) {
    const auto& cp = problems.conditions[i];
    if (cp.weight > problems.conditions[main].weight) main = i;
    if (!named) continue;
    ConditionLoads l{cp.name,
                     cp.weight,
                     p0.point(i).analysis().hub->objective,
                     p1.point(i).analysis().hub->objective,
                     p0.point(i).analysis().hub->amplitude_Nb,
                     p1.point(i).analysis().hub->amplitude_Nb};
    res.conditions.push_back(l);
  }
  res.loads0 = p0.point(main).analysis().hub->amplitude_Nb;
  res.loads = p1.point(main).analysis().hub->amplitude_Nb;
  for (std::size_t i = 0; i < p1.size(); ++i) {
    const pipeline::Analysis& a = p1.point(i).analysis();
    if (!a.stability) continue;
    for (const std::string& name : sensitivity::root_names(a)) {
      const sensitivity::FunctionId id = *sensitivity::parse_function("alpha_" + name);
      const std::optional<double> real = sensitivity::value_of(a, id);
      if (!real || !(*real > 0.0)) continue;
      sensitivity::FunctionId freq = id;
      freq.kind = sensitivity::FunctionKind::root_frequency;
      const std::string function = sensitivity::condition_function_name(problems, static_cast<int>(i), id);
      UnstableRoot u{
          name, problems.conditions[i].name, *real, sensitivity::value_of(a, freq).value_or(0.0), {}};
      for (const auto& b : res.constraints)
        if (b.function == function) u.constraint = b.name;
      res.unstable_roots.push_back(u);
    }
  }
  res.total_s = seconds_since(start);
  return res;
}

}  // namespace rotoropt::optimize
