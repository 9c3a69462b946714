// rotoropt: thin command-line front end to the library.
//   rotoropt modes CASE.toml [--elements N] [--json PATH|-] [--count N]
//   rotoropt analyze CASE.toml [--elements N] [--json PATH|-] [--no-stability]
// Exit status: 0 success, 2 bad input (case file or command line), 3 analysis did not converge,
// 1 anything else (a bug). Every error is one line on standard error.
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <charconv>
#include <filesystem>
#include <iostream>
#include <optional>
#include <string>
#include <system_error>

#include "rotoropt/commands/commands.hpp"
#include "rotoropt/core/errors.hpp"
#include "rotoropt/input/plausibility.hpp"
#include "rotoropt/input/remesh.hpp"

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

rotoropt::input::CaseInput load(const std::string& path, std::optional<int> elements) {
  auto c = rotoropt::input::read_case(path);
  if (elements) c = rotoropt::input::with_elements(c, *elements);
  return c;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"rotoropt: aeroelastic analysis and optimization of helicopter rotor blades"};
  app.require_subcommand(1);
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

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "error: " << one_line(e.what()) << " (see --help)\n";
    return 2;
  }
  try {
    // The flags first: a bad flag is reported before the case is read.
    std::optional<int> n_elements;
    if (elements) n_elements = flag_integer("--elements", *elements, 1, rotoropt::input::kMaxBladeElements);
    const int n_count = count ? flag_integer("--count", *count, 10, 1000) : 12;
    check_json_path(json_path);
    if (modes->parsed())
      rotoropt::commands::emit(rotoropt::commands::modes(load(case_path, n_elements), n_count), json_path);
    if (analyze->parsed())
      rotoropt::commands::emit(rotoropt::commands::analyze(load(case_path, n_elements), !no_stability),
                               json_path);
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
