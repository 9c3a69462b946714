#include <fmt/format.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <optional>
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

// One line if DIR holds a finished run of this case (its history.json, written last, names this case
// key and as many records and iterations as the recorder holds), else nothing. Reads only.
std::optional<std::string> finished_run(const std::filesystem::path& dir, const std::string& key) {
  std::error_code ec;
  const std::filesystem::path hp = dir / "history.json", db = dir / "recorder.sqlite";
  if (!std::filesystem::is_regular_file(hp, ec) || !std::filesystem::is_regular_file(db, ec))
    return std::nullopt;
  std::ifstream in(hp, std::ios::binary);
  const nlohmann::json h = nlohmann::json::parse(in, nullptr, false);
  if (h.is_discarded() || !h.is_object() || h.value("case_key", std::string()) != key ||
      !h.contains("counts") || !h["counts"].contains("records") || !h.contains("iterations"))
    return std::nullopt;
  const recorder::RecordedRun run = recorder::read_recorder(db.string());
  if (run.case_key != key || h["counts"]["records"].get<std::size_t>() != run.analyses.size() ||
      h["iterations"].size() != run.iterations.size())
    return std::nullopt;
  return fmt::format(
      "{}: the run is finished ({}, J* {:.6e}, {} iterations, {} analyses); --resume changes nothing",
      dir.string(), h.value("status", std::string("?")),
      h.contains("optimum") ? h["optimum"].value("objective", 0.0) : 0.0, h["counts"].value("iterations", 0),
      h["counts"].value("analyses", 0));
}

}  // namespace

int optimize(const input::CaseInput& c, const OptimizeCommandOptions& o, std::ostream& log) {
  if (!c.optimization.given)
    throw InputError(
        fmt::format("{}: optimization: missing table (the problem to solve: docs/input.md)", c.path));
  if (o.out_dir.empty()) throw InputError("--out: a directory is required");
  const optimize::Algorithm algorithm =
      o.optimizer.value_or(optimize::parse_algorithm(c.optimization.optimizer));
  optimize::require_available(algorithm);
  optimize::RotorOptimizationOptions ro;
  ro.algorithm = algorithm;
  ro.method = o.method.value_or(sensitivity::parse_method(c.optimization.sensitivity));
  ro.max_iterations = c.optimization.max_iterations;
  ro.ftol_rel = c.optimization.ftol_rel;
  ro.ftol_abs = c.optimization.ftol_abs;
  ro.feasibility_tolerance = c.optimization.feasibility_tolerance;
  // The recorder's key: the case text and the optimizer settings, and the start if one is given.
  const std::string text = o.case_text ? *o.case_text : read_text(c.path);
  std::string key_text =
      fmt::format("rotoropt-optimize 1\n{}\n{}\n{}\n", text, optimize::algorithm_name(ro.algorithm),
                  sensitivity::method_name(ro.method));
  if (o.start) {
    key_text += "start";
    for (Eigen::Index j = 0; j < o.start->size(); ++j) key_text += fmt::format(" {:a}", (*o.start)[j]);
    key_text += "\n";
  }
  const std::string key = fnv1a(key_text);
  const std::filesystem::path out_dir(o.out_dir), db_path = out_dir / "recorder.sqlite";
  // --resume of a run that finished: nothing to do, and nothing is touched.
  if (o.resume)
    if (const std::optional<std::string> done = finished_run(out_dir, key)) {
      log << *done << "\n";
      return 0;
    }

  // Everything is checked before anything is written: the problem, the design space, the baseline
  // analysis and the constraints against it (optimize_rotor, before on_ready), then the recorder.
  const sensitivity::ConditionProblems problems = sensitivity::make_condition_problems(c);
  const pipeline::Problem& problem = problems.conditions.front().problem;
  const section::DesignSpace space(c, problem.section_model);
  ro.threads = o.threads;
  if (o.start) optimize::check_start(space, *o.start, "start");
  ro.start = o.start;
  nlohmann::ordered_json meta;
  meta["case"] = c.path;
  meta["optimizer"] = optimize::algorithm_name(ro.algorithm);
  meta["sensitivity"] = sensitivity::method_name(ro.method);
  meta["design_variables"] = space.names();
  std::optional<recorder::CaseRecorder> rec;
  std::deque<recorder::AnalysisRecord> replay;
  std::size_t recorded_iterations = 0;
  ro.on_ready = [&] {
    std::error_code ec;
    const bool existed = std::filesystem::exists(out_dir, ec);
    if (!o.resume && !existed) {
      std::filesystem::create_directories(out_dir, ec);
      if (ec || !std::filesystem::is_directory(out_dir))
        throw InputError(fmt::format("--out: cannot create the directory {} ({})", o.out_dir, ec.message()));
    }
    try {
      rec.emplace(db_path.string(), key, meta.dump(), o.resume);
    } catch (...) {
      if (!existed) std::filesystem::remove(out_dir, ec);  // the empty directory made above
      throw;
    }
    for (auto& r : rec->analyses()) replay.push_back(std::move(r));
    recorded_iterations = rec->iterations().size();
    if (o.resume) {
      int analyses = 0, sensitivities = 0;
      for (const auto& r : replay)
        for (const auto& [stage, sec] : r.timing_s)
          analyses += stage == "analysis", sensitivities += stage == "sensitivity";
      log << fmt::format(
          "resume {}: {} recorded analyses to replay ({} records, {} sensitivities), {} iterations\n",
          rec->path(), analyses, replay.size(), sensitivities, recorded_iterations);
    }
    const std::string conditions =
        c.conditions.empty()
            ? std::string()
            : fmt::format(
                  " at {} flight conditions ({} objective)", c.conditions.size(),
                  c.optimization.objective == input::ConditionObjective::worst ? "worst" : "weighted");
    log << fmt::format("optimize {}: {} over {} variables{}, sensitivities by {}\n", c.path,
                       optimize::algorithm_name(ro.algorithm), space.size(), conditions,
                       sensitivity::method_name(ro.method));
    log << fmt::format("{:>4} {:>12} {:>8} {:>10} {:>9} {:>8} {:>8}  {}\n", "iter", "J", "J/J0", "max g",
                       "step", "analyses", "time s", "active constraints");
  };
  ro.replay = [&](const Eigen::VectorXd& x, bool gradients) -> std::optional<optimize::PointRecord> {
    // The run repeats itself exactly (cold-started analyses): the next record is this point's, or the
    // replay has ended.
    if (replay.empty()) return std::nullopt;
    const recorder::AnalysisRecord& r = replay.front();
    if (!(r.x.size() == x.size() && r.x == x) || (gradients && r.ok && r.gradient.size() == 0)) {
      log << fmt::format("     the replay ends at record {}: this run asks for another point\n", r.id);
      replay.clear();
      return std::nullopt;
    }
    optimize::PointRecord p = from_record(r);
    replay.pop_front();
    return p;
  };
  // TEST-ONLY (core/test_hooks.hpp): ROTOROPT_TEST_KILL_AFTER_ANALYSES=N kills the process (SIGKILL)
  // once N new records are written, so that a test can resume an interrupted run.
  const int kill_after = test_hooks().kill_after_analyses;
  int new_points = 0;
  const auto start = std::chrono::steady_clock::now();
  ro.on_point = [&](const optimize::PointRecord& p) {
    recorder::AnalysisRecord r = to_record(p);
    rec->record_analysis(r);
    if (++new_points == kill_after) std::raise(SIGKILL);
  };
  ro.on_message = [&](const std::string& m) { log << "     " << m << "\n"; };
  const bool constrained = !c.optimization.stability.empty() || !c.optimization.frequencies.empty() ||
                           c.optimization.autorotation_minimum.has_value();
  ro.on_iteration = [&](const optimize::IterationLog& l) {
    const optimize::Iteration& it = l.it;
    std::string act = it.phase.empty() ? "" : "[" + it.phase + "] ";
    for (std::size_t k = 0; k < l.active.size(); ++k) act += (k ? ", " : "") + l.active[k];
    const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    const std::string gmax = constrained ? fmt::format("{:.3e}", it.max_constraint) : std::string("-");
    log << fmt::format("{:>4} {:>12.6e} {:>8.4f} {:>10} {:>9.2e} {:>8} {:>8.1f}  {}\n", it.iteration,
                       l.objective, it.f, gmax, it.step, l.analyses, t, act);
    log.flush();
    if (static_cast<std::size_t>(it.iteration) >= recorded_iterations) {
      recorder::IterationRecord ir;
      ir.iteration = it.iteration, ir.objective = l.objective, ir.max_constraint = it.max_constraint;
      ir.step = it.step, ir.elapsed_s = l.elapsed_s, ir.active = it.active, ir.analyses = l.analyses;
      ir.feasible = optimize::within_tolerance(it.max_constraint, ro.feasibility_tolerance), ir.x = it.x;
      rec->record_iteration(ir);
    }
  };
  const optimize::RotorOptimizationResult r = optimize::optimize_rotor(problems, space, ro);

  // optimum.toml: the input case with the optimum design.
  const std::string header = fmt::format(
      "The optimum of {} by rotoropt optimize ({}, {}): J = {:.6e} ({:+.1f} %), {}, iteration {} kept: {}.\n"
      "The rest of the case is as given; load it with modes, analyze, sensitivity or optimize.",
      c.path, optimize::algorithm_name(ro.algorithm), sensitivity::method_name(ro.method), r.values[0],
      100.0 * (r.values[0] / r.values0[0] - 1.0), optimize::status_name(r.nlp.status), r.nlp.kept_iteration,
      r.nlp.kept_reason);
  write_file_atomic((std::filesystem::path(o.out_dir) / "optimum.toml").string(),
                    input::case_with_design(text, c.path, c, r.D, header));

  // history.json.
  nlohmann::ordered_json h;
  h["case"] = c.path;
  h["optimizer"] = optimize::algorithm_name(ro.algorithm);
  h["sensitivity"] = sensitivity::method_name(ro.method);
  h["status"] = optimize::status_name(r.nlp.status);
  h["message"] = r.nlp.message;
  h["case_key"] = key;
  h["termination"] = {{"ftol_rel", ro.ftol_rel},
                      {"ftol_abs", ro.ftol_abs},
                      {"max_iterations", ro.max_iterations},
                      {"feasibility_tolerance", ro.feasibility_tolerance}};
  // The reported point: which line of the log, why, and its largest scaled violation.
  h["kept"] = {{"iteration", r.nlp.kept_iteration},
               {"phase", r.nlp.kept_phase.empty() ? std::string("optimizer") : r.nlp.kept_phase},
               {"feasible", r.nlp.feasible},
               {"reason", r.nlp.kept_reason},
               {"max_violation", r.max_violation},
               {"constraint", r.worst_constraint}};
  h["restoration"] = r.nlp.restoration;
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
  h["start"] = vector_json(r.start);  // the optimizer's first iterate: x0 unless a start was given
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
  if (!r.conditions.empty()) {
    h["objective_form"] = r.worst_objective ? "worst" : "weighted";
    nlohmann::ordered_json conds = nlohmann::ordered_json::array();
    for (const auto& cl : r.conditions) {
      nlohmann::ordered_json a, b;
      for (int i = 0; i < 6; ++i) a[load_names[i]] = cl.loads0[i], b[load_names[i]] = cl.loads[i];
      conds.push_back({{"name", cl.name},
                       {"weight", cl.weight},
                       {"objective_initial", cl.objective0},
                       {"objective_optimum", cl.objective},
                       {"hub_loads_4p_initial", a},
                       {"hub_loads_4p_optimum", b}});
    }
    h["conditions"] = conds;
  }
  // Every root of every condition at the optimum: the unstable ones, said in words in the log too.
  nlohmann::ordered_json unstable = nlohmann::ordered_json::array();
  for (const auto& u : r.unstable_roots)
    unstable.push_back({{"root", u.label},
                        {"condition", u.condition},
                        {"alpha", u.alpha},
                        {"omega", u.omega},
                        {"constrained", !u.constraint.empty()},
                        {"constraint", u.constraint}});
  h["unstable_roots"] = unstable;
  nlohmann::ordered_json its = nlohmann::ordered_json::array();
  for (const auto& l : r.history) {
    nlohmann::ordered_json j;
    j["iteration"] = l.it.iteration;
    j["objective"] = l.objective;
    j["objective_scaled"] = l.it.f;
    j["max_constraint"] = l.it.max_constraint;
    j["feasible"] = optimize::within_tolerance(l.it.max_constraint, ro.feasibility_tolerance);
    j["phase"] = l.it.phase.empty() ? std::string("optimizer") : l.it.phase;
    j["active"] = l.active;
    j["step"] = l.it.step;
    j["evaluations"] = l.it.evaluations;
    j["elapsed_s"] = l.elapsed_s;
    j["functions"] = l.values;
    its.push_back(j);
  }
  h["iterations"] = its;
  // The counts, defined once (docs/optimization.md): the same in the log, here, the recorder and the report.
  h["counts"] = {{"iterations", r.nlp.iterations},
                 {"restoration_iterations", r.nlp.restoration_iterations},
                 {"analyses", r.analyses},
                 {"sensitivities", r.sensitivities},
                 {"failed_points", r.failed_points},
                 {"perturbed_analyses", r.perturbed_analyses},
                 {"records", rec->analyses().size()},
                 {"replayed", r.replayed},
                 {"replayed_analyses", r.replayed_analyses},
                 {"replayed_sensitivities", r.replayed_sensitivities}};
  h["timing_s"] = {{"analysis", r.analysis_s},
                   {"sensitivity", r.sensitivity_s},
                   {"replayed", r.replayed_s},
                   {"total", r.total_s}};
  require_finite(h, "history.json");
  write_file_atomic((std::filesystem::path(o.out_dir) / "history.json").string(), h.dump(1) + "\n");

  const std::string kept_line =
      r.nlp.kept_phase.empty() ? fmt::format("iteration {}", r.nlp.kept_iteration)
                               : fmt::format("iteration {} ({})", r.nlp.kept_iteration, r.nlp.kept_phase);
  log << fmt::format("kept {}: {}\n", kept_line, r.nlp.kept_reason);
  if (!r.nlp.feasible)
    log << fmt::format(
        "warning: {}: the reported design is NOT feasible: it violates {} by {:.2e} (scaled)\n", c.path,
        r.worst_constraint, r.max_violation);
  const std::string replayed = r.replayed > 0 ? fmt::format(" (replayed: {} analyses, {} sensitivities)",
                                                            r.replayed_analyses, r.replayed_sensitivities)
                                              : std::string();
  log << fmt::format(
      "{}: {} ({}); J {:.6e} -> {:.6e} ({:+.1f} %) at {}, {} iterations, {} analyses, {} sensitivities, "
      "{} failed points{}, {:.1f} s\n",
      c.path, optimize::status_name(r.nlp.status), r.nlp.message, r.values0[0], r.values[0],
      100.0 * (r.values[0] / r.values0[0] - 1.0), kept_line, r.nlp.iterations, r.analyses, r.sensitivities,
      r.failed_points, replayed, r.total_s);
  for (const auto& u : r.unstable_roots)
    log << fmt::format(
        "unstable at the optimum: {}{} alpha = +{:.5f}/rev (at {:.4f}/rev), {}\n", u.label,
        u.condition.empty() ? "" : "@" + u.condition, u.alpha, u.omega,
        u.constraint.empty() ? "not constrained" : "constrained by " + u.constraint + ", violated");
  if (r.unstable_roots.empty()) log << "every root of every condition is stable at the optimum\n";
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
