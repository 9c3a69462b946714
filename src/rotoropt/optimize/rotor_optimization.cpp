#include "rotoropt/optimize/rotor_optimization.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>

#include "rotoropt/core/errors.hpp"
#include "rotoropt/sensitivity/functions.hpp"

namespace rotoropt::optimize {

namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

constexpr double kStabilityUnit = 0.01;  // per rev: the stability constraints' scale
// The optimizer sees g + kInnerMargin ≤ 0: its solutions end within round-off of the bound, and the
// margin keeps the optimum strictly inside, so that re-analysing optimum.toml satisfies g ≤ 0.
constexpr double kInnerMargin = 1e-6;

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
  pipeline::Analysis base = pipeline::run(problem, space.full_design(res.x0), {true, true, true});
  res.constraints = behaviour_constraints(problem.input, base);
  res.functions = {"objective"};
  for (const auto& b : res.constraints)
    if (std::find(res.functions.begin(), res.functions.end(), b.function) == res.functions.end())
      res.functions.push_back(b.function);
  // The monitored behaviour parameters: those the baseline has and no constraint uses.
  const sensitivity::FunctionTable table0 = sensitivity::function_values(base);
  for (const char* f :
       {"omega_1L", "omega_1F", "omega_1T", "autorotation", "alpha_1L", "alpha_1F", "alpha_1T"})
    if (std::find(table0.names.begin(), table0.names.end(), f) != table0.names.end() &&
        std::find(res.functions.begin(), res.functions.end(), f) == res.functions.end())
      res.monitored.push_back(f);
  // The Floquet stage runs at every point if a constraint or a monitored parameter needs it.
  const bool stability =
      has_stability(res.constraints) ||
      std::any_of(res.monitored.begin(), res.monitored.end(), sensitivity::is_stability_function);
  auto monitored_of = [&](const pipeline::Analysis& a) {
    std::map<std::string, double> out;
    if (res.monitored.empty()) return out;
    const sensitivity::FunctionTable t = sensitivity::function_values(a);
    for (const std::string& f : res.monitored) {
      const auto it = std::find(t.names.begin(), t.names.end(), f);
      if (it != t.names.end()) out[f] = t.values[it - t.names.begin()];
    }
    return out;
  };
  const int nf = static_cast<int>(res.functions.size()), m = static_cast<int>(res.constraints.size());
  std::vector<int> row(m);
  for (int i = 0; i < m; ++i)
    row[i] =
        static_cast<int>(std::find(res.functions.begin(), res.functions.end(), res.constraints[i].function) -
                         res.functions.begin());
  const double J0 = base.hub->objective;
  if (!(J0 > 0.0)) throw ConvergenceError("optimization: the initial design has no 4/rev hub loads (J = 0)");

  // The analysis of the last point evaluated without gradients, for its gradients.
  std::optional<std::pair<Eigen::VectorXd, pipeline::Analysis>> last;
  last.emplace(res.x0, std::move(base));
  sensitivity::SensitivityOptions so;
  so.method = opt.method;
  so.functions = res.functions;

  auto values_of = [&](const pipeline::Analysis& a) {
    const sensitivity::FunctionTable t = sensitivity::function_values(a);
    Eigen::VectorXd v(nf);
    for (int k = 0; k < nf; ++k) {
      const auto it = std::find(t.names.begin(), t.names.end(), res.functions[k]);
      v[k] = t.values[it - t.names.begin()];
    }
    return v;
  };
  // The point's record: a replayed one, or a new analysis (and sensitivity) at x.
  auto compute = [&](const Eigen::VectorXd& x, bool gradients) -> PointRecord {
    if (opt.replay)
      if (std::optional<PointRecord> r = opt.replay(x, gradients)) {
        ++res.replayed;
        return *r;
      }
    PointRecord p;
    p.x = x;
    p.functions = res.functions;
    try {
      const Clock::time_point t0 = Clock::now();
      if (!gradients) {
        pipeline::Analysis a = pipeline::run(problem, space.full_design(x), {true, stability, true});
        p.values = values_of(a);
        p.monitored = monitored_of(a);
        p.timing_s.emplace_back("analysis", seconds_since(t0));
        res.analysis_s += seconds_since(t0);
        ++res.analyses;
        last.emplace(x, std::move(a));
      } else {
        sensitivity::Sensitivity s;
        if (last && last->first == x) {
          s = sensitivity::evaluate(problem, space, x, so, std::move(last->second));
          last.reset();
        } else {
          // The analysis with the stage the monitored parameters need, then the sensitivities on it.
          pipeline::Analysis a = pipeline::run(problem, space.full_design(x), {true, stability, true});
          const double analysis_s = seconds_since(t0);
          s = sensitivity::evaluate(problem, space, x, so, std::move(a));
          s.analyses += 1;
          for (auto& [stage, sec] : s.timing_s)
            if (stage == "analysis" || stage == "total") sec += analysis_s;
          if (std::none_of(s.timing_s.begin(), s.timing_s.end(),
                           [](const auto& st) { return st.first == "analysis"; }))
            s.timing_s.insert(s.timing_s.begin(), {"analysis", analysis_s});
        }
        p.monitored = monitored_of(s.analysis);
        res.analyses += s.analyses;  // the baseline if it ran one, and any finite-difference analyses
        p.values = s.values;
        p.gradient = s.gradient;
        p.timing_s = s.timing_s;
        for (const auto& [stage, sec] : s.timing_s) {
          if (stage == "analysis") res.analysis_s += sec;
          if (stage == "sensitivity") res.sensitivity_s += sec;
        }
        ++res.sensitivities;
      }
    } catch (const ConvergenceError& e) {
      p.ok = false;
      p.failure = e.what();
      p.values.resize(0);
      p.gradient.resize(0, 0);
    }
    if (opt.on_point) opt.on_point(p);
    return p;
  };

  Problem nlp;
  nlp.x0 = Eigen::VectorXd::Zero(n);
  for (int j = 0; j < n; ++j) nlp.x0[j] = (res.x0[j] - lo[j]) / range[j];
  nlp.lower = Eigen::VectorXd::Zero(n);
  nlp.upper = Eigen::VectorXd::Ones(n);
  nlp.constraints = m;
  std::map<std::string, double> last_values;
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
    last_values.clear();
    for (int k = 0; k < nf; ++k) last_values[res.functions[k]] = p.values[k];
    for (const auto& [f, v] : p.monitored) last_values[f] = v;
    return e;
  };

  Settings s;
  s.algorithm = opt.algorithm;
  s.max_iterations = opt.max_iterations;
  s.ftol_rel = opt.ftol_rel;
  s.ftol_abs = opt.ftol_abs / J0;  // J's absolute tolerance on J/J₀
  s.feasibility = kInnerMargin;    // g ≤ 0 for the constraints as given
  s.on_message = opt.on_message;
  s.on_iteration = [&](const Iteration& it) {
    IterationLog log;
    log.it = it;
    log.objective = it.f * J0;
    for (int i : it.active) log.active.push_back(res.constraints[i].name);
    log.elapsed_s = seconds_since(start);
    log.values = last_values;
    if (opt.on_iteration) opt.on_iteration(log);
    res.history.push_back(std::move(log));
  };
  if (opt.before_minimize) opt.before_minimize(nlp);
  res.nlp = minimize(nlp, s);
  res.x = (lo.array() + res.nlp.x.array().min(1.0).max(0.0) * range.array()).matrix();
  res.D = space.full_design(res.x);
  // The functions at both ends, from their own analyses (the optimum re-checked, not taken from the
  // optimizer's last evaluation).
  const pipeline::Analysis a0 = pipeline::run(problem, space.full_design(res.x0), {true, stability, false});
  const pipeline::Analysis a1 = pipeline::run(problem, res.D, {true, stability, false});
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
