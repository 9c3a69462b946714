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
      if (a.stability->find(s.label) == nullptr) {
        std::string known;
        for (const auto& r : a.stability->roots) known += (known.empty() ? "" : ", ") + r.label;
        throw InputError(
            fmt::format("{}: the Floquet stage has no root {} (its roots: {}; more with "
                        "analysis.stability_modes)",
                        s.at, s.label, known));
      }
      out.push_back({fmt::format("alpha_{} + {:g} <= 0", s.label, s.margin), "alpha_" + s.label, -s.margin,
                     true, kStabilityUnit});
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

RotorOptimizationResult optimize_rotor(const pipeline::Problem& problem, const section::DesignSpace& space,
                                       const RotorOptimizationOptions& opt) {
  const Clock::time_point start = Clock::now();
  RotorOptimizationResult res;
  const int n = space.size();
  if (n == 0)
    throw InputError(fmt::format("{}: [design_variables] leaves no variable free", problem.input.path));
  const Eigen::VectorXd lo = space.lower(), hi = space.upper(), range = hi - lo;
  res.x0 = space.x0();

  // The baseline: the constraints' functions are checked against it (labels), J₀ scales the objective.
  // With stability, for the constraints and for the monitored roots.
  sensitivity::DesignPoint base(problem, space, res.x0, true);
  res.constraints = behaviour_constraints(problem.input, base.analysis());
  res.functions = {"objective"};
  for (const auto& b : res.constraints)
    if (std::find(res.functions.begin(), res.functions.end(), b.function) == res.functions.end())
      res.functions.push_back(b.function);
  // The monitored behaviour parameters: those the baseline has and no constraint uses.
  for (const char* f :
       {"omega_1L", "omega_1F", "omega_1T", "autorotation", "alpha_1L", "alpha_1F", "alpha_1T"})
    if (sensitivity::value_of(base.analysis(), *sensitivity::parse_function(f)) &&
        std::find(res.functions.begin(), res.functions.end(), f) == res.functions.end())
      res.monitored.push_back(f);
  // The Floquet stage runs at every point if a constraint or a monitored parameter needs it.
  const bool stability =
      has_stability(res.constraints) ||
      std::any_of(res.monitored.begin(), res.monitored.end(), sensitivity::is_stability_function);
  const std::vector<sensitivity::FunctionId> monitored_ids = sensitivity::parse_functions(res.monitored);
  auto monitored_of = [&](const pipeline::Analysis& a) {
    std::map<std::string, double> out;
    if (res.monitored.empty()) return out;
    for (std::size_t k = 0; k < res.monitored.size(); ++k)
      if (const std::optional<double> v = sensitivity::value_of(a, monitored_ids[k]))
        out[res.monitored[k]] = *v;
    return out;
  };
  const int nf = static_cast<int>(res.functions.size()), m = static_cast<int>(res.constraints.size());
  std::vector<int> row(m);
  for (int i = 0; i < m; ++i)
    row[i] =
        static_cast<int>(std::find(res.functions.begin(), res.functions.end(), res.constraints[i].function) -
                         res.functions.begin());
  const double J0 = base.analysis().hub->objective;
  if (!(J0 > 0.0)) throw ConvergenceError("optimization: the initial design has no 4/rev hub loads (J = 0)");

  if (opt.on_ready) opt.on_ready();

  // The last point analysed, if it is the previous record's (or the baseline before any record): its
  // values or gradients are then computed about that same analysis.
  std::optional<sensitivity::DesignPoint> last;
  last.emplace(std::move(base));
  const std::vector<sensitivity::FunctionId> function_ids = sensitivity::parse_functions(res.functions);
  auto values_of = [&](const pipeline::Analysis& a) {
    Eigen::VectorXd v(nf);
    for (int k = 0; k < nf; ++k) {
      const std::optional<double> f = sensitivity::value_of(a, function_ids[k]);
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
      std::optional<sensitivity::DesignPoint> point;
      if (last && last->x() == x) {
        point.swap(last);
      } else {
        last.reset();
        fresh = true;
        point.emplace(problem, space, x, stability);
      }
      p.values = values_of(point->analysis());
      p.monitored = monitored_of(point->analysis());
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

  Problem nlp;
  nlp.x0 = Eigen::VectorXd::Zero(n);
  for (int j = 0; j < n; ++j) nlp.x0[j] = (res.x0[j] - lo[j]) / range[j];
  nlp.lower = Eigen::VectorXd::Zero(n);
  nlp.upper = Eigen::VectorXd::Ones(n);
  nlp.constraints = m;
  // Every function at each point evaluated (scaled x), for the iteration log.
  std::vector<std::pair<Eigen::VectorXd, std::map<std::string, double>>> seen;
  nlp.evaluate = [&](const Eigen::VectorXd& xs, bool gradients) {
    const Eigen::VectorXd x = (lo.array() + xs.array().min(1.0).max(0.0) * range.array()).matrix();
    const PointRecord p = compute(x, gradients);
    Evaluation e;
    if (!p.ok) {
      e.ok = false;
      e.failure = p.failure;
      return e;
    }
    e.f = p.values[0] / J0;
    e.g.resize(m);
    for (int i = 0; i < m; ++i) {
      const BehaviourConstraint& b = res.constraints[i];
      e.g[i] = (b.upper ? p.values[row[i]] - b.bound : b.bound - p.values[row[i]]) / b.scale + kInnerMargin;
    }
    if (gradients) {
      // d/dx̃ = d/dx (u − l).
      const Eigen::MatrixXd G = p.gradient * range.asDiagonal();
      e.df = G.row(0).transpose() / J0;
      e.dg.resize(m, n);
      for (int i = 0; i < m; ++i) {
        const BehaviourConstraint& b = res.constraints[i];
        e.dg.row(i) = (b.upper ? 1.0 : -1.0) / b.scale * G.row(row[i]);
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
  s.describe_constraint = [&](int i, double g) { return describe(res.constraints[i], g - kInnerMargin); };
  s.on_message = opt.on_message;
  s.on_iteration = [&](const Iteration& it) {
    IterationLog log;
    log.it = it;
    log.objective = it.f * J0;
    for (int i : it.active) log.active.push_back(res.constraints[i].name);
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
  res.x = (lo.array() + res.nlp.x.array().min(1.0).max(0.0) * range.array()).matrix();
  res.D = space.full_design(res.x);
  res.max_violation = res.nlp.g.size() > 0 ? res.nlp.g.maxCoeff() - kInnerMargin : 0.0;
  if (res.nlp.kept_worst >= 0) res.worst_constraint = res.constraints[res.nlp.kept_worst].name;
  // The functions at both ends, from their own analyses (the optimum re-checked, not taken from the
  // optimizer's last evaluation).
  const sensitivity::DesignPoint p0(problem, space, res.x0, stability, nullptr, false);
  const sensitivity::DesignPoint p1(problem, space, res.x, stability, nullptr, false);
  const pipeline::Analysis& a0 = p0.analysis();
  const pipeline::Analysis& a1 = p1.analysis();
  res.values0 = values_of(a0);
  res.values = values_of(a1);
  res.monitored0 = monitored_of(a0);
  res.monitored1 = monitored_of(a1);
  res.loads0 = a0.hub->amplitude_Nb;
  res.loads = a1.hub->amplitude_Nb;
  res.total_s = seconds_since(start);
  return res;
}

}  // namespace rotoropt::optimize
