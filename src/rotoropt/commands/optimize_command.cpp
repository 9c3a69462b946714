#include <fmt/format.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>

#include "rotoropt/commands/commands.hpp"
#include "rotoropt/core/errors.hpp"
#include "rotoropt/core/output.hpp"
#include "rotoropt/core/test_hooks.hpp"
#include "rotoropt/input/case_writer.hpp"
#include "rotoropt/optimize/rotor_optimization.hpp"
#include "rotoropt/pipeline/analysis.hpp"
#include "rotoropt/recorder/recorder.hpp"
#include "rotoropt/section/design_space.hpp"

#include <csignal>
#include <cstdlib>
#include <deque>

namespace rotoropt::commands {

namespace {

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(fmt::format("{}: cannot read file", path));
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

nlohmann::ordered_json vector_json(const Eigen::VectorXd& v) {
  nlohmann::ordered_json a = nlohmann::ordered_json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) a.push_back(v[i]);
  return a;
}

// FNV-1a, 64 bits: a stable key of the case text and the settings (std::hash need not be stable).
std::string fnv1a(const std::string& text) {
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char ch : text) h = (h ^ ch) * 1099511628211ull;
  return fmt::format("{:016x}", h);
}

recorder::AnalysisRecord to_record(const optimize::PointRecord& p) {
  recorder::AnalysisRecord r;
  r.x = p.x, r.ok = p.ok, r.failure = p.failure, r.functions = p.functions;
  r.values = p.values, r.gradient = p.gradient, r.timing_s = p.timing_s;
  return r;
}

optimize::PointRecord from_record(const recorder::AnalysisRecord& r) {
  optimize::PointRecord p;
  p.x = r.x, p.ok = r.ok, p.failure = r.failure, p.functions = r.functions;
  p.values = r.values, p.gradient = r.gradient, p.timing_s = r.timing_s;
  return p;
}

}  // namespace

int optimize(const input::CaseInput& c, const OptimizeCommandOptions& o, std::ostream& log) {
  if (!c.optimization.given)
    throw InputError(
        fmt::format("{}: optimization: missing table (the problem to solve: docs/input.md)", c.path));
  if (o.out_dir.empty()) throw InputError("--out: a directory is required");
  const optimize::Algorithm algorithm =
      o.optimizer.value_or(optimize::parse_algorithm(c.optimization.optimizer));
  optimize::require_available(algorithm);  // before anything is written
  std::error_code ec;
  std::filesystem::create_directories(o.out_dir, ec);
  if (ec || !std::filesystem::is_directory(o.out_dir))
    throw InputError(fmt::format("--out: cannot create the directory {} ({})", o.out_dir, ec.message()));

  const pipeline::Problem problem = pipeline::make_problem(c);
  const section::DesignSpace space(c, problem.section_model);
  optimize::RotorOptimizationOptions ro;
  ro.algorithm = algorithm;
  const std::string method_text = c.optimization.sensitivity;
  ro.method = o.method.value_or(sensitivity::parse_method(method_text));
  ro.max_iterations = c.optimization.max_iterations;
  ro.ftol_rel = c.optimization.ftol_rel;
  ro.ftol_abs = c.optimization.ftol_abs;
  // The recorder: every analysis and iteration committed as it ends; --resume replays the analyses.
  const std::string text = read_text(c.path);
  const std::string key =
      fnv1a(fmt::format("rotoropt-optimize 1\n{}\n{}\n{}\n", text, optimize::algorithm_name(ro.algorithm),
                        sensitivity::method_name(ro.method)));
  nlohmann::ordered_json meta;
  meta["case"] = c.path;
  meta["optimizer"] = optimize::algorithm_name(ro.algorithm);
  meta["sensitivity"] = sensitivity::method_name(ro.method);
  meta["design_variables"] = space.names();
  recorder::CaseRecorder rec((std::filesystem::path(o.out_dir) / "recorder.sqlite").string(), key,
                             meta.dump(), o.resume);
  std::deque<recorder::AnalysisRecord> replay;
  for (auto& r : rec.analyses()) replay.push_back(std::move(r));
  const std::size_t recorded_iterations = rec.iterations().size();
  if (o.resume)
    log << fmt::format("resume {}: {} recorded analyses to replay, {} iterations\n", rec.path(),
                       replay.size(), recorded_iterations);
  ro.replay = [&](const Eigen::VectorXd& x, bool gradients) -> std::optional<optimize::PointRecord> {
    // The run repeats itself exactly (cold-started analyses): the next record is this point's, or the
    // replay has ended.
    if (replay.empty()) return std::nullopt;
    const recorder::AnalysisRecord& r = replay.front();
    if (!(r.x.size() == x.size() && r.x == x) || (gradients && r.ok && r.gradient.size() == 0)) {
      log << fmt::format("     the replay ends at analysis {}: this run asks for another point\n", r.id);
      replay.clear();
      return std::nullopt;
    }
    optimize::PointRecord p = from_record(r);
    replay.pop_front();
    return p;
  };
  // TEST-ONLY (core/test_hooks.hpp): ROTOROPT_TEST_KILL_AFTER_ANALYSES=N kills the process (SIGKILL)
  // once N new analyses are recorded, so that a test can resume an interrupted run.
  const int kill_after = test_hooks().kill_after_analyses;
  int new_points = 0;
  const auto start = std::chrono::steady_clock::now();
  log << fmt::format("optimize {}: {} over {} variables, sensitivities by {}\n", c.path,
                     optimize::algorithm_name(ro.algorithm), space.size(),
                     sensitivity::method_name(ro.method));
  log << fmt::format("{:>4} {:>12} {:>8} {:>10} {:>9} {:>8} {:>8}  {}\n", "iter", "J", "J/J0", "max g",
                     "step", "analyses", "time s", "active constraints");
  int points = 0;
  ro.on_point = [&](const optimize::PointRecord& p) {
    ++points;
    recorder::AnalysisRecord r = to_record(p);
    rec.record_analysis(r);
    if (++new_points == kill_after) std::raise(SIGKILL);
  };
  ro.on_message = [&](const std::string& m) { log << "     " << m << "\n"; };
  ro.on_iteration = [&](const optimize::IterationLog& l) {
    const optimize::Iteration& it = l.it;
    std::string act;
    for (const auto& a : l.active) act += (act.empty() ? "" : ", ") + a;
    const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    const std::string gmax = c.optimization.stability.empty() && c.optimization.frequencies.empty() &&
                                     !c.optimization.autorotation_minimum
                                 ? std::string("-")
                                 : fmt::format("{:.3e}", it.max_constraint);
    log << fmt::format("{:>4} {:>12.6e} {:>8.4f} {:>10} {:>9.2e} {:>8} {:>8.1f}  {}\n", it.iteration,
                       l.objective, it.f, gmax, it.step, points + 1, t, act);
    log.flush();
    if (static_cast<std::size_t>(it.iteration) >= recorded_iterations) {
      recorder::IterationRecord ir;
      ir.iteration = it.iteration, ir.objective = l.objective, ir.max_constraint = it.max_constraint;
      ir.step = it.step, ir.elapsed_s = l.elapsed_s, ir.active = it.active, ir.analyses = points + 1;
      ir.feasible = it.max_constraint <= 1e-6, ir.x = it.x;
      rec.record_iteration(ir);
    }
  };
  const optimize::RotorOptimizationResult r = optimize::optimize_rotor(problem, space, ro);

  // optimum.toml: the input case with the optimum design.
  const std::string header = fmt::format(
      "The optimum of {} by rotoropt optimize ({}, {}): J = {:.6e} ({:+.1f} %), {}.\nThe rest of the case "
      "is as given; load it with modes, analyze, sensitivity or optimize.",
      c.path, optimize::algorithm_name(ro.algorithm), sensitivity::method_name(ro.method), r.values[0],
      100.0 * (r.values[0] / r.values0[0] - 1.0), optimize::status_name(r.nlp.status));
  write_file_atomic((std::filesystem::path(o.out_dir) / "optimum.toml").string(),
                    input::case_with_design(text, c.path, c, r.D, header));

  // history.json.
  nlohmann::ordered_json h;
  h["case"] = c.path;
  h["optimizer"] = optimize::algorithm_name(ro.algorithm);
  h["sensitivity"] = sensitivity::method_name(ro.method);
  h["status"] = optimize::status_name(r.nlp.status);
  h["message"] = r.nlp.message;
  h["termination"] = {
      {"ftol_rel", ro.ftol_rel}, {"ftol_abs", ro.ftol_abs}, {"max_iterations", ro.max_iterations}};
  h["section"] = c.blade.section == input::SectionKind::boxbeam ? "boxbeam" : "generic";
  nlohmann::ordered_json elements = nlohmann::ordered_json::array();  // span stations r/R of the mesh
  for (int e = 0; e < problem.mesh.num_elements(); ++e)
    elements.push_back({{"element", e + 1},
                        {"r_start", problem.mesh.rotor.hub_offset + problem.mesh.elements[e].x0},
                        {"r_end", problem.mesh.rotor.hub_offset + problem.mesh.elements[e].x1}});
  h["elements"] = elements;
  h["design_variables"] = space.names();
  h["lower"] = vector_json(space.lower());
  h["upper"] = vector_json(space.upper());
  h["x0"] = vector_json(r.x0);
  h["x"] = vector_json(r.x);
  nlohmann::ordered_json cons = nlohmann::ordered_json::array();
  for (const auto& b : r.constraints)
    cons.push_back({{"name", b.name},
                    {"function", b.function},
                    {"bound", b.bound},
                    {"upper", b.upper},
                    {"scale", b.scale}});
  h["constraints"] = cons;
  nlohmann::ordered_json f0, f1;
  for (std::size_t k = 0; k < r.functions.size(); ++k) {
    f0[r.functions[k]] = r.values0[static_cast<Eigen::Index>(k)];
    f1[r.functions[k]] = r.values[static_cast<Eigen::Index>(k)];
  }
  for (const auto& [f, v] : r.monitored0) f0[f] = v;
  for (const auto& [f, v] : r.monitored1) f1[f] = v;
  h["initial"] = f0;
  h["optimum"] = f1;
  h["monitored"] = r.monitored;
  nlohmann::ordered_json l0, l1;
  const char* load_names[6] = {"Fx", "Fy", "Fz", "Mx", "My", "Mz"};
  for (int i = 0; i < 6; ++i) l0[load_names[i]] = r.loads0[i], l1[load_names[i]] = r.loads[i];
  h["hub_loads_4p_initial"] = l0;
  h["hub_loads_4p_optimum"] = l1;
  h["objective_change_percent"] = 100.0 * (r.values[0] / r.values0[0] - 1.0);
  nlohmann::ordered_json its = nlohmann::ordered_json::array();
  for (const auto& l : r.history) {
    nlohmann::ordered_json j;
    j["iteration"] = l.it.iteration;
    j["objective"] = l.objective;
    j["objective_scaled"] = l.it.f;
    j["max_constraint"] = l.it.max_constraint;
    j["feasible"] = l.it.max_constraint <= 1e-6;
    j["active"] = l.active;
    j["step"] = l.it.step;
    j["evaluations"] = l.it.evaluations;
    j["elapsed_s"] = l.elapsed_s;
    j["functions"] = l.values;
    its.push_back(j);
  }
  h["iterations"] = its;
  h["counts"] = {{"iterations", r.nlp.iterations},
                 {"analyses", r.analyses},
                 {"sensitivities", r.sensitivities},
                 {"failed_points", r.nlp.failed_evaluations},
                 {"replayed", r.replayed}};
  h["timing_s"] = {{"analysis", r.analysis_s}, {"sensitivity", r.sensitivity_s}, {"total", r.total_s}};
  require_finite(h, "history.json");
  write_file_atomic((std::filesystem::path(o.out_dir) / "history.json").string(), h.dump(1) + "\n");

  log << fmt::format(
      "{}: {} ({}); J {:.6e} -> {:.6e} ({:+.1f} %), {} iterations, {} analyses, {} sensitivities, "
      "{:.1f} s\n",
      c.path, optimize::status_name(r.nlp.status), r.nlp.message, r.values0[0], r.values[0],
      100.0 * (r.values[0] / r.values0[0] - 1.0), r.nlp.iterations, r.analyses, r.sensitivities, r.total_s);
  switch (r.nlp.status) {
    case optimize::Status::converged:
      return 0;
    case optimize::Status::iteration_limit:
      return kExitIterationLimit;
    case optimize::Status::infeasible:
      return kExitInfeasible;
    case optimize::Status::failed:
      break;
  }
  throw ConvergenceError(fmt::format("optimization failed: {}", r.nlp.message));
}

}  // namespace rotoropt::commands
