#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numeric>
#include <optional>
#include <stdexcept>

#include "rotoropt/commands/commands.hpp"
#include "rotoropt/core/errors.hpp"
#include "rotoropt/core/parallel.hpp"
#include "rotoropt/core/test_hooks.hpp"
#include "rotoropt/pipeline/analysis.hpp"
#include "rotoropt/section/design_space.hpp"
#include "rotoropt/sensitivity/condition_points.hpp"
#include "rotoropt/sensitivity/design_point.hpp"
#include "rotoropt/sensitivity/finite_difference.hpp"
#include "rotoropt/sensitivity/functions.hpp"
#include "rotoropt/sensitivity/gradient_check.hpp"

namespace rotoropt::commands {

namespace {

using Clock = std::chrono::steady_clock;
constexpr int kLargest = 3;  // gradient entries shown per function in the table

// A gradient entry for the table: three significant decimals, never "-0".
std::string entry(double g) {
  return g == 0.0 ? "0" : fmt::format("{:.3e}", g);
}
// A function value: six significant digits, never "-0".
std::string value(double v) {
  return v == 0.0 ? "0" : fmt::format("{:.6g}", v);
}

nlohmann::ordered_json row_json(const Eigen::MatrixXd& m, Eigen::Index r) {
  nlohmann::ordered_json j = nlohmann::ordered_json::array();
  for (Eigen::Index k = 0; k < m.cols(); ++k) j.push_back(m(r, k) == 0.0 ? 0.0 : m(r, k));
  return j;
}

// TEST-ONLY (core/test_hooks.hpp): ROTOROPT_TEST_PERTURB_GRADIENT multiplies a function's gradient.
void apply_test_perturbation(sensitivity::Sensitivity& s) {
  const std::optional<GradientPerturbation>& p = test_hooks().perturb_gradient;
  if (!p) return;
  const auto it = std::find(s.functions.begin(), s.functions.end(), p->function);
  if (it == s.functions.end())
    throw std::invalid_argument(fmt::format(
        "ROTOROPT_TEST_PERTURB_GRADIENT: function '{}' was not computed (test-only hook)", p->function));
  s.gradient.row(it - s.functions.begin()) *= 1.0 + p->relative;
}

// The worst entry of one function's row of a gradient check: the failing entry with the largest
// relative error if any fails, else the entry with the largest relative error.
struct Agreement {
  double worst = 0.0;  // max_j |g_j − d_j| / max(max_j |d_j|, tiny), d the chosen difference
  int variable = 0;    // the reported entry
  bool passed = true;
};
Agreement agreement(const sensitivity::GradientCheck& chk, Eigen::Index k) {
  Agreement a;
  const Eigen::RowVectorXd g = chk.analytic.row(k), d = chk.difference.row(k);
  const double norm = std::max(d.cwiseAbs().maxCoeff(), std::numeric_limits<double>::min());
  bool reported_failed = false;
  double reported = -1.0;
  for (Eigen::Index j = 0; j < g.size(); ++j) {
    const double e =
        std::isfinite(g[j]) ? std::abs(g[j] - d[j]) / norm : std::numeric_limits<double>::infinity();
    const bool failed = chk.failed(k, j) || !std::isfinite(e);
    if (failed) a.passed = false;
    a.worst = std::max(a.worst, e);
    if ((failed && !reported_failed) || (failed == reported_failed && e > reported)) {
      reported = e, reported_failed = failed, a.variable = static_cast<int>(j);
    }
  }
  return a;
}

double finite_or_max(double v) {
  return std::isfinite(v) ? v : std::numeric_limits<double>::max();
}

nlohmann::ordered_json finite_row_json(const Eigen::MatrixXd& m, Eigen::Index r) {
  nlohmann::ordered_json j = nlohmann::ordered_json::array();
  for (Eigen::Index k = 0; k < m.cols(); ++k) j.push_back(finite_or_max(m(r, k)));
  return j;
}

nlohmann::ordered_json timing_json(const std::vector<std::pair<std::string, double>>& timing) {
  nlohmann::ordered_json j = nlohmann::ordered_json::object();
  for (const auto& [stage, seconds] : timing)
    j[stage] = j.contains(stage) ? j[stage].get<double>() + seconds : seconds;
  return j;
}

}  // namespace

Report sensitivity(const input::CaseInput& c, const SensitivityCommandOptions& o,
                   const Eigen::VectorXd* x_given) {
  if (o.check && o.method == sensitivity::Method::fd_central)
    throw InputError("--check: compares --method with fd-central, so --method fd-central would check itself");
  if (!(o.step > 0.0) || !std::isfinite(o.step))
    throw InputError(fmt::format("--step: must be positive (got {})", o.step));
  if (!(o.tolerance > 0.0) || !std::isfinite(o.tolerance))
    throw InputError(fmt::format("--tolerance: must be positive (got {})", o.tolerance));
  const sensitivity::ConditionProblems problems = sensitivity::make_condition_problems(c);
  const pipeline::Problem& problem = problems.conditions.front().problem;
  const section::DesignSpace space(c, problem.section_model);
  const Eigen::VectorXd x = x_given ? space.free_values(design_of(c, x_given)) : space.x0();
  const bool stability = o.functions.empty() || std::any_of(o.functions.begin(), o.functions.end(),
                                                            sensitivity::is_stability_function);
  sensitivity::ConditionPoints points(problems, space, x, stability, o.threads);
  const std::vector<sensitivity::ConditionFunction> ids = points.function_ids(o.functions);
  sensitivity::Sensitivity s;
  s.design_variables = space.names();
  for (const auto& f : ids) s.functions.push_back(f.name);
  s.values = points.values(ids);
  sensitivity::Gradients g = points.gradients(ids, o.method, {o.step});
  s.method = sensitivity::method_name(g.method);
  s.method_reason = std::move(g.method_reason);
  s.gradient = std::move(g.gradient);
  s.analyses = static_cast<int>(points.size()) + g.analyses;
  s.timing_s = points.take_timing();
  apply_test_perturbation(s);

  // --check (docs/sensitivity.md, "Check mode"): central differences at a step chosen per function and
  // per variable (gradient_check.hpp), of the functions of design points warm-started from this one and
  // converged as the finite differences' are.
  std::optional<sensitivity::GradientCheck> chk;
  std::vector<Agreement> agree;
  double reference_seconds = 0.0;
  sensitivity::GradientCheckOptions co;
  co.tolerance = o.tolerance;
  co.variable_names = space.names();
  for (double& h : co.steps) h *= o.step / 1e-4;  // --step: the ladder's last rung but one
  if (o.check) {
    const Clock::time_point t0 = Clock::now();
    // Per condition: its functions, and its objective where the combined one needs it.
    const std::size_t nc = points.size();
    std::vector<pipeline::Problem> fd_problems;
    std::vector<pipeline::WarmStart> warms;
    std::vector<std::vector<sensitivity::FunctionId>> local(nc);
    const bool combined = problems.named() &&
                          std::any_of(ids.begin(), ids.end(), [](const auto& f) { return f.condition < 0; });
    for (std::size_t i = 0; i < nc; ++i) {
      fd_problems.push_back(sensitivity::finite_difference_problem(problems.conditions[i].problem));
      warms.push_back(pipeline::warm_start(points.point(i).analysis()));
      if (combined && problems.conditions[i].weight > 0.0) local[i].push_back(sensitivity::FunctionId{});
      for (const auto& fid : ids)
        if ((fid.condition == static_cast<int>(i) || (!problems.named() && fid.condition < 0)) &&
            std::find(local[i].begin(), local[i].end(), fid.id) == local[i].end())
          local[i].push_back(fid.id);
    }
    const std::vector<std::string> names = space.names();
    auto f = [&](const Eigen::VectorXd& xp) {
      std::string moved = "nothing";
      for (Eigen::Index i = 0; i < xp.size(); ++i)
        if (xp[i] != x[i]) moved = names[static_cast<std::size_t>(i)];
      std::vector<Eigen::VectorXd> v(nc);
      for_each_task(nc, o.threads, [&](std::size_t i) {
        if (!local[i].empty())
          v[i] =
              sensitivity::perturbed_values(fd_problems[i], points.point(i), warms[i], xp, local[i], moved);
      });
      const auto at = [&](std::size_t i, const sensitivity::FunctionId& id) {
        return v[i][std::find(local[i].begin(), local[i].end(), id) - local[i].begin()];
      };
      Eigen::VectorXd out(static_cast<Eigen::Index>(ids.size()));
      for (std::size_t k = 0; k < ids.size(); ++k) {
        const auto& fid = ids[k];
        double value = 0.0;
        if (fid.condition >= 0 || !problems.named()) {
          value = at(static_cast<std::size_t>(std::max(fid.condition, 0)), fid.id);
        } else {
          double sum = 0.0, weights = 0.0, worst = -1.0;
          for (std::size_t i = 0; i < nc; ++i) {
            const double w = problems.conditions[i].weight;
            if (!(w > 0.0)) continue;
            const double J = at(i, sensitivity::FunctionId{});
            sum += w * J, weights += w, worst = std::max(worst, J);
          }
          value = problems.objective == input::ConditionObjective::worst ? worst : sum / weights;
        }
        out[static_cast<Eigen::Index>(k)] = value;
      }
      return out;
    };
    chk = sensitivity::check_gradient(f, x, space.scale(), s.gradient, co);
    reference_seconds = std::chrono::duration<double>(Clock::now() - t0).count();
    for (Eigen::Index k = 0; k < chk->analytic.rows(); ++k) agree.push_back(agreement(*chk, k));
  }

  const int n = static_cast<int>(s.design_variables.size());
  Report rep;
  auto& j = rep.json;
  j["design_variables"] = s.design_variables;
  nlohmann::ordered_json functions = nlohmann::ordered_json::object();
  for (std::size_t k = 0; k < s.functions.size(); ++k)
    functions[s.functions[k]] = {{"value", s.values[static_cast<Eigen::Index>(k)]},
                                 {"gradient", row_json(s.gradient, static_cast<Eigen::Index>(k))}};
  j["functions"] = functions;
  j["timing_s"] = timing_json(s.timing_s);
  j["method"] = s.method;
  if (!s.method_reason.empty()) j["method_reason"] = s.method_reason;
  j["analyses"] = s.analyses;

  std::string t = fmt::format("design sensitivities: {} ({}, {} design variables, {} {})\n", c.path, s.method,
                              n, s.analyses, s.analyses == 1 ? "analysis" : "analyses");
  if (!s.method_reason.empty()) t += "  " + s.method_reason + "\n";
  // The function column fits the longest name (at a condition: alpha_2L@high_speed).
  std::size_t w = 16;
  for (const std::string& f : s.functions) w = std::max(w, f.size());
  t += fmt::format("  {:<{}} {:>13}   largest gradient entries (d function / d variable)\n", "function", w,
                   "value");
  std::vector<int> order(static_cast<std::size_t>(n));
  for (std::size_t k = 0; k < s.functions.size(); ++k) {
    const Eigen::RowVectorXd g = s.gradient.row(static_cast<Eigen::Index>(k));
    std::iota(order.begin(), order.end(), 0);
    const int shown = std::min(kLargest, n);
    std::partial_sort(order.begin(), order.begin() + shown, order.end(),
                      [&g](int a, int b) { return std::abs(g[a]) > std::abs(g[b]); });
    t += fmt::format("  {:<{}} {:>13}  ", s.functions[k], w, value(s.values[static_cast<Eigen::Index>(k)]));
    for (int i = 0; i < shown; ++i)
      t += fmt::format(" {:>12} {:>10}", s.design_variables[static_cast<std::size_t>(order[i])],
                       entry(g[order[i]]));
    t += "\n";
  }
  t += "  units: trim in degrees, frequencies and Floquet roots per rev";
  t += c.blade.section == input::SectionKind::boxbeam ? ", box dimensions in inches\n" : "\n";
  std::string times;
  for (const auto& [stage, seconds] : s.timing_s) times += fmt::format(" {} {:.3f} s,", stage, seconds);
  if (!times.empty()) times.pop_back();
  t += "  wall time:" + times + "\n";

  if (o.check) {
    std::vector<std::string> failed;
    nlohmann::ordered_json cf = nlohmann::ordered_json::object();
    t += fmt::format(
        "check of {} against fd-central (steps {:g} to {:g} x scale chosen per entry, {} analyses, {:.3f} "
        "s), "
        "tolerance {:g}\n",
        s.method, co.steps.front(), co.steps.back(), chk->evaluations, reference_seconds, o.tolerance);
    t += fmt::format("  {:<{}} {:>16}   {:<12} {:>10} {:>10}\n", "function", w, "worst rel. error",
                     "at variable", "step", "noise");
    for (std::size_t k = 0; k < s.functions.size(); ++k) {
      const Eigen::Index r = static_cast<Eigen::Index>(k);
      const Agreement& a = agree[k];
      const std::string& where = s.design_variables[static_cast<std::size_t>(a.variable)];
      const double step = chk->step(r, a.variable), noise = chk->noise(r, a.variable);
      const std::string worst = std::isfinite(a.worst) ? entry(a.worst) : "non-finite";
      if (!a.passed) failed.push_back(fmt::format("{} ({} at {})", s.functions[k], worst, where));
      // The failing entries, each with the step it used and the noise estimated there.
      nlohmann::ordered_json entries = nlohmann::ordered_json::array();
      for (Eigen::Index jv = 0; jv < chk->analytic.cols(); ++jv)
        if (chk->failed(r, jv) || !std::isfinite(chk->analytic(r, jv)))
          entries.push_back({{"variable", s.design_variables[static_cast<std::size_t>(jv)]},
                             {"gradient", finite_or_max(chk->analytic(r, jv))},
                             {"reference", chk->difference(r, jv)},
                             {"relative_error", finite_or_max(chk->error(r, jv))},
                             {"step", chk->step(r, jv)},
                             {"noise", finite_or_max(chk->noise(r, jv))}});
      // A non-finite error (a non-finite gradient) is reported as failed, and written as null-free JSON.
      cf[s.functions[k]] = {{"worst_relative_error", finite_or_max(a.worst)},
                            {"variable", where},
                            {"passed", a.passed},
                            {"step", step},
                            {"noise", finite_or_max(noise)},
                            {"reference_gradient", row_json(chk->difference, r)},
                            {"steps", row_json(chk->step, r)},
                            {"noise_estimates", finite_row_json(chk->noise, r)},
                            {"failed_entries", entries}};
      t += fmt::format("  {:<{}} {:>16}   {:<12} {:>10} {:>10}{}\n", s.functions[k], w, worst, where,
                       entry(step), std::isfinite(noise) ? entry(noise) : "non-finite",
                       a.passed ? "" : "   FAILED");
      for (Eigen::Index jv = 0; jv < chk->analytic.cols(); ++jv)
        if (chk->failed(r, jv) && jv != a.variable)
          t += fmt::format("  {:<{}} {:>16}   {:<12} {:>10} {:>10}   FAILED\n", "", w,
                           entry(finite_or_max(chk->error(r, jv))),
                           s.design_variables[static_cast<std::size_t>(jv)], entry(chk->step(r, jv)),
                           entry(finite_or_max(chk->noise(r, jv))));
    }
    nlohmann::ordered_json ladder = nlohmann::ordered_json::array();
    for (double h : co.steps) ladder.push_back(h);
    j["check"] = {{"reference", "fd-central"},
                  {"step", o.step},
                  {"steps", ladder},
                  {"tolerance", o.tolerance},
                  {"passed", failed.empty()},
                  {"analyses", chk->evaluations},
                  {"timing_s", {{"sensitivity", reference_seconds}}},
                  {"functions", cf}};
    if (failed.empty()) {
      t += "  passed: every function within the tolerance or the estimated noise of its differences\n";
    } else {
      std::string list;
      for (const std::string& f : failed) list += (list.empty() ? "" : ", ") + f;
      rep.failure = fmt::format(
          "--check: {} of {} functions disagree with fd-central beyond the tolerance {:g} and the noise: {}",
          failed.size(), s.functions.size(), o.tolerance, list);
      t += "  FAILED: " + list + "\n";
    }
  }
  rep.table = t;
  return rep;
}

}  // namespace rotoropt::commands
