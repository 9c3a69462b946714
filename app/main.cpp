// rotoropt: thin command-line front end to the library.
//   rotoropt modes CASE.toml [--elements N] [--json PATH|-] [--count N]
//   rotoropt analyze CASE.toml [--elements N] [--json PATH|-] [--no-stability]
//   rotoropt sensitivity CASE.toml [--method direct|adjoint|auto|fd|fd-central] [--functions a,b,...] [--json
//   PATH|-]
//                        [--elements N] [--check] [--tolerance T] [--step S]
//   rotoropt optimize CASE.toml --out DIR [--optimizer ...] [--sensitivity ...] [--resume]
//   rotoropt report DIR [DIR...] [--out OUT]
//   rotoropt sweep CASE.toml --parameter KEY=START:STOP:STEP|KEY=v1,v2,... [--parameter ...] --out DIR
//                  [--threads N] [--condition NAME] [--elements N]
//   rotoropt --version
// Exit status: 0 success, 2 bad input (case file or command line), 3 analysis did not converge,
// 4 and 5 `optimize` stopped at its iteration limit or infeasible, 6 a failed `sensitivity --check`,
// 1 anything else (a bug). Every error is one line on standard error.
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <optional>
#include <string>
#include <system_error>
#include <vector>

#include "rotoropt/commands/commands.hpp"
#include "rotoropt/core/errors.hpp"
#include "rotoropt/input/plausibility.hpp"
#include "rotoropt/input/remesh.hpp"
#include "rotoropt/version.hpp"

namespace {

std::string one_line(std::string s) {
  std::replace_if(
      s.begin(), s.end(), [](char c) { return c == '\n' || c == '\r'; }, ' ');
  return s;
}

// The integer value of option `flag`, given as `text`, within [lo, hi]; InputError otherwise.
int flag_integer(const std::string& flag, const std::string& text, int lo, int hi) {
  int v = 0;
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, v);
  if (text.empty() || ec == std::errc::invalid_argument || ptr != end)
    throw rotoropt::InputError(
        fmt::format("{}: expected an integer between {} and {} (got \"{}\")", flag, lo, hi, one_line(text)));
  if (ec == std::errc::result_out_of_range || v < lo || v > hi)
    throw rotoropt::InputError(
        fmt::format("{}: must be between {} and {} (got {})", flag, lo, hi, one_line(text)));
  return v;
}

// The number value of option `flag`, given as `text`, in (lo, hi]; InputError otherwise.
double flag_number(const std::string& flag, const std::string& text, double lo, double hi) {
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || end != text.c_str() + text.size() || !std::isfinite(v))
    throw rotoropt::InputError(
        fmt::format("{}: expected a number in ({:g}, {:g}] (got \"{}\")", flag, lo, hi, one_line(text)));
  if (!(v > lo && v <= hi))
    throw rotoropt::InputError(
        fmt::format("{}: must be in ({:g}, {:g}] (got {})", flag, lo, hi, one_line(text)));
  return v;
}

// A comma-separated list of names (spaces around the names ignored); InputError for an empty name.
std::vector<std::string> flag_list(const std::string& flag, const std::string& text) {
  std::vector<std::string> out;
  std::size_t begin = 0;
  while (true) {
    const std::size_t comma = text.find(',', begin);
    std::string name = text.substr(begin, comma == std::string::npos ? std::string::npos : comma - begin);
    name.erase(0, name.find_first_not_of(" \t"));
    name.erase(name.find_last_not_of(" \t") + 1);
    if (name.empty())
      throw rotoropt::InputError(fmt::format("{}: empty name in the list \"{}\"", flag, one_line(text)));
    out.push_back(name);
    if (comma == std::string::npos) return out;
    begin = comma + 1;
  }
}

// A --json destination must be standard output or a file in an existing folder: checked before the
// analysis runs, so that a typo does not cost the run.
void check_json_path(const std::string& path) {
  if (path.empty() || path == "-") return;
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path p(path);
  if (fs::is_directory(p, ec))
    throw rotoropt::InputError(fmt::format("--json: {}: is a folder, not a file", path));
  const fs::path dir = p.has_parent_path() ? p.parent_path() : fs::path(".");
  if (!fs::is_directory(dir, ec))
    throw rotoropt::InputError(fmt::format("--json: {}: folder {} does not exist", path, dir.string()));
}

// Levenshtein distance of two option names.
std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = up;
    }
  }
  return row[b.size()];
}

bool is_number(const std::string& s) {
  char* end = nullptr;
  std::strtod(s.c_str(), &end);
  return !s.empty() && end == s.c_str() + s.size();
}

// The first argument that looks like an option but is none of the options of the (sub)command it
// follows, as one line naming it and the closest known option, e.g. "optimize: unknown option
// --ouput (did you mean --out?)"; nothing if every option is known. CLI11 reports a missing required
// option before an unknown one (`optimize CASE --ouput X` would say only "--out is required"), so a
// failed parse is explained by this first.
std::optional<std::string> unknown_option(const CLI::App& app, int argc, char** argv) {
  const CLI::App* scope = &app;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--") return std::nullopt;
    if (arg.size() < 2 || arg[0] != '-' || is_number(arg)) {
      if (scope == &app) {
        const auto subs = app.get_subcommands([&](const CLI::App* s) { return s->get_name() == arg; });
        if (!subs.empty()) scope = subs.front();
      }
      continue;
    }
    const std::string name = arg.substr(0, arg.find('='));
    const CLI::Option* known = nullptr;
    std::string closest;
    std::size_t closest_distance = std::string::npos;
    for (const CLI::Option* o : scope->get_options()) {
      std::vector<std::string> names;
      for (const std::string& l : o->get_lnames()) names.push_back("--" + l);
      for (const std::string& s : o->get_snames()) names.push_back("-" + s);
      for (const std::string& n : names) {
        if (n == name) known = o;
        // A prefix (--no-stab) counts as one edit.
        const std::size_t d = n.rfind(name, 0) == 0 ? 1 : edit_distance(name, n);
        if (n.size() > 2 && d < closest_distance) closest = n, closest_distance = d;
      }
    }
    if (known) {
      if (known->get_items_expected_max() > 0 && name.size() == arg.size()) ++i;  // its value
      continue;
    }
    const std::string where = scope == &app ? "rotoropt" : scope->get_name();
    std::string message = fmt::format("{}: unknown option {}", where, one_line(name));
    if (closest_distance <= std::max<std::size_t>(2, name.size() / 3))
      message += fmt::format(" (did you mean {}?)", closest);
    return message;
  }
  return std::nullopt;
}

rotoropt::input::CaseInput load(const std::string& path, std::optional<int> elements) {
  auto c = rotoropt::input::read_case(path);
  if (elements) c = rotoropt::input::with_elements(c, *elements);
  // An idealized case (widened stiffness and hinge ranges) says so in one line, on stderr so that a
  // --json - on stdout stays JSON.
  if (const auto notice = rotoropt::input::plausibility_notice(c)) std::cerr << *notice << "\n";
  return c;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"rotoropt: aeroelastic analysis and optimization of helicopter rotor blades"};
  app.require_subcommand(1);
  app.set_version_flag("--version",
                       fmt::format("rotoropt {} (commit {})", rotoropt::kVersion, rotoropt::kCommit),
                       "print the version and the commit it was built from");
  std::string case_path, json_path;
  // Flags with numbers are read as text and checked here, so that their errors have the program's
  // one-line form and no value is silently ignored.
  std::optional<std::string> elements, count;

  auto* modes = app.add_subcommand(
      "modes", "rotating natural frequencies and mode labels (Eq. 5), autorotational inertia");
  modes->add_option("case", case_path, "case file (TOML)")->required();
  modes->add_option("--elements", elements, "re-mesh with N equal elements");
  modes->add_option("--json", json_path, "write JSON results to PATH, or '-' for standard output");
  modes->add_option("--count", count, "number of modes to list (10 to 1000, default 12)");

  auto* analyze =
      app.add_subcommand("analyze", "trimmed periodic response, 4/rev hub loads and objective (Eq. 22)");
  analyze->add_option("case", case_path, "case file (TOML)")->required();
  analyze->add_option("--elements", elements, "re-mesh with N equal elements");
  analyze->add_option("--json", json_path, "write JSON results to PATH, or '-' for standard output");
  bool no_stability = false;
  analyze->add_flag("--no-stability", no_stability, "skip the Floquet stability analysis");
  // Several flight conditions: one of them, and the threads that analyse them at once.
  std::optional<std::string> condition, threads;
  for (CLI::App* sub : {analyze}) {
    sub->add_option("--condition", condition, "analyse only this [[flight_conditions]] entry");
    sub->add_option("--threads", threads,
                    "flight conditions analysed at once (default: the machine's cores)");
  }

  auto* sens = app.add_subcommand(
      "sensitivity",
      "values and design gradients of the objective and behaviour functions (docs/sensitivity.md)");
  sens->add_option("case", case_path, "case file (TOML)")->required();
  sens->add_option("--elements", elements, "re-mesh with N equal elements");
  sens->add_option("--json", json_path, "write JSON results to PATH, or '-' for standard output");
  std::optional<std::string> method, functions, tolerance, step;
  sens->add_option("--method", method,
                   "direct (default), adjoint, auto (the cheaper of the two), fd or fd-central");
  sens->add_option("--functions", functions, "comma-separated function names (default: all)");
  bool check = false;
  sens->add_flag("--check", check,
                 "compare --method (default direct) with fd-central; exit 6 on disagreement");
  sens->add_option("--tolerance", tolerance, "--check: largest relative error accepted (default 1e-4)");
  sens->add_option("--step", step,
                   "finite-difference step, times each variable's scale factor (default 1e-4)");
  sens->add_option("--condition", condition, "differentiate only at this [[flight_conditions]] entry");
  sens->add_option("--threads", threads, "flight conditions analysed at once (default: the machine's cores)");

  auto* opt = app.add_subcommand(
      "optimize",
      "minimise the 4/rev hub loads under the case's [optimization] constraints (docs/optimization.md)");
  opt->add_option("case", case_path, "case file (TOML) with an [optimization] table")->required();
  std::string out_dir;
  opt->add_option("--out", out_dir, "directory for optimum.toml, history.json and the recorder")->required();
  std::optional<std::string> optimizer, opt_sensitivity;
  opt->add_option("--optimizer", optimizer, "slsqp, ccsaq or ipopt (default: optimization.optimizer)");
  opt->add_option("--sensitivity", opt_sensitivity,
                  "direct, adjoint, auto or fd (default: optimization.sensitivity)");
  bool resume = false;
  opt->add_flag("--resume", resume, "continue the run recorded in --out, replaying its analyses");
  opt->add_option("--threads", threads, "flight conditions analysed at once (default: the machine's cores)");

  auto* rep = app.add_subcommand(
      "report", "figures and an HTML page of one or several optimization runs (docs/report.md)");
  std::vector<std::string> report_dirs;
  rep->add_option("runs", report_dirs, "run directories (the --out of rotoropt optimize)")->required();
  std::string report_out;
  rep->add_option("--out", report_out, "directory for the figures and index.html (default RUN/report)");

  auto* swp = app.add_subcommand(
      "sweep", "the analysis with stability over a grid of case values, in parallel (docs/sweep.md)");
  swp->add_option("case", case_path, "case file (TOML)")->required();
  std::vector<std::string> sweep_parameters;
  swp->add_option("--parameter", sweep_parameters,
                  "KEY=START:STOP:STEP (inclusive) or KEY=v1,v2,...; several: their Cartesian product")
      ->required()
      ->allow_extra_args(false);
  std::string sweep_out;
  swp->add_option("--out", sweep_out, "directory for sweep.csv and sweep.json")->required();
  std::optional<std::string> sweep_threads, sweep_elements;
  swp->add_option("--threads", sweep_threads, "points analysed at once (default: the hardware threads)");
  std::string sweep_condition;
  swp->add_option("--condition", sweep_condition, "the [[flight_conditions]] entry to sweep about");
  swp->add_option("--elements", sweep_elements, "re-mesh every point with N equal elements");

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    if (const std::optional<std::string> unknown = unknown_option(app, argc, argv)) {
      std::cerr << "error: " << *unknown << "\n";
      return 2;
    }
    std::cerr << "error: " << one_line(e.what()) << " (see --help)\n";
    return 2;
  }
  try {
    // The flags first: a bad flag is reported before the case is read.
    std::optional<int> n_elements;
    if (elements) n_elements = flag_integer("--elements", *elements, 1, rotoropt::input::kMaxBladeElements);
    const int n_count = count ? flag_integer("--count", *count, 10, 1000) : 12;
    rotoropt::commands::SensitivityCommandOptions so;
    if (method) {
      try {
        so.method = rotoropt::sensitivity::parse_method(*method);
      } catch (const std::invalid_argument& e) {
        throw rotoropt::InputError(fmt::format("--method: {}", one_line(e.what())));
      }
    }
    if (functions) so.functions = flag_list("--functions", *functions);
    if (tolerance) so.tolerance = flag_number("--tolerance", *tolerance, 0.0, 1.0);
    if (step) so.step = flag_number("--step", *step, 0.0, 0.1);
    so.check = check;
    if (check && so.method == rotoropt::sensitivity::Method::fd_central)
      throw rotoropt::InputError(
          "--check: compares --method with fd-central; --method fd-central would check itself");
    // A value that would be ignored is refused.
    if (tolerance && !check) throw rotoropt::InputError("--tolerance: used only with --check");
    using rotoropt::sensitivity::Method;
    if (step && !check &&
        (so.method == Method::direct || so.method == Method::adjoint || so.method == Method::automatic))
      throw rotoropt::InputError(
          "--step: used only by finite differences (--method fd or fd-central, or --check)");
    const int n_threads = threads ? flag_integer("--threads", *threads, 1, 1024) : 0;
    so.threads = n_threads;
    // --condition: that flight condition alone, as a single-condition case.
    auto select = [&](rotoropt::input::CaseInput c) {
      if (!condition) return c;
      if (c.conditions.empty())
        throw rotoropt::InputError(fmt::format("--condition: {} has no [[flight_conditions]] (got \"{}\")",
                                               c.path, one_line(*condition)));
      return rotoropt::input::condition_case(c, rotoropt::input::condition_index(c, *condition));
    };
    check_json_path(json_path);
    if (modes->parsed())
      rotoropt::commands::emit(rotoropt::commands::modes(load(case_path, n_elements), n_count), json_path);
    if (analyze->parsed())
      rotoropt::commands::emit(
          rotoropt::commands::analyze(select(load(case_path, n_elements)), !no_stability, nullptr, n_threads),
          json_path);
    if (opt->parsed()) {
      rotoropt::commands::OptimizeCommandOptions oo;
      oo.out_dir = out_dir;
      oo.resume = resume;
      oo.threads = n_threads;
      if (optimizer) {
        try {
          oo.optimizer = rotoropt::optimize::parse_algorithm(*optimizer);
        } catch (const std::invalid_argument& e) {
          throw rotoropt::InputError(fmt::format("--optimizer: {}", one_line(e.what())));
        }
      }
      if (opt_sensitivity) {
        try {
          oo.method = rotoropt::sensitivity::parse_method(*opt_sensitivity);
        } catch (const std::invalid_argument& e) {
          throw rotoropt::InputError(fmt::format("--sensitivity: {}", one_line(e.what())));
        }
        if (*oo.method == Method::fd_central)
          throw rotoropt::InputError("--sensitivity: fd-central is not offered to the optimizer (use fd)");
      }
      return rotoropt::commands::optimize(load(case_path, std::nullopt), oo, std::cout);
    }
    if (rep->parsed()) return rotoropt::commands::report(report_dirs, report_out, std::cout);
    if (swp->parsed()) {
      rotoropt::commands::SweepCommandOptions wo;
      wo.parameters = sweep_parameters;
      wo.out_dir = sweep_out;
      if (sweep_threads) wo.threads = flag_integer("--threads", *sweep_threads, 1, 1024);
      if (sweep_elements)
        wo.elements = flag_integer("--elements", *sweep_elements, 1, rotoropt::input::kMaxBladeElements);
      wo.condition = sweep_condition;
      wo.program = fmt::format("rotoropt {} (commit {})", rotoropt::kVersion, rotoropt::kCommit);
      return rotoropt::commands::sweep(case_path, wo, std::cout);
    }
    if (sens->parsed()) {
      const rotoropt::commands::Report r =
          rotoropt::commands::sensitivity(select(load(case_path, n_elements)), so);
      rotoropt::commands::emit(r, json_path);
      if (!r.failure.empty()) {
        std::cerr << "error: " << one_line(r.failure) << "\n";
        return rotoropt::commands::kExitCheckFailed;
      }
    }
    return 0;
  } catch (const rotoropt::InputError& e) {
    std::cerr << "error: " << one_line(e.what()) << "\n";
    return 2;
  } catch (const rotoropt::ConvergenceError& e) {
    std::cerr << "not converged: " << one_line(e.what()) << "\n";
    return 3;
  } catch (const std::exception& e) {
    std::cerr << "error: " << one_line(e.what()) << "\n";
    return 1;
  }
}
