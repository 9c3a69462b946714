// rotoropt: thin command-line front end to the library.
//   rotoropt modes CASE.toml [--elements N] [--json PATH|-]
//   rotoropt analyze CASE.toml [--elements N] [--json PATH|-] [--no-stability]
// Exit status: 0 success, 2 bad input, 3 analysis did not converge, 1 anything else.
#include <fmt/format.h>
#include <CLI/CLI.hpp>

#include <iostream>

#include "rotoropt/commands/commands.hpp"
#include "rotoropt/core/errors.hpp"
#include "rotoropt/input/remesh.hpp"

namespace {

rotoropt::input::CaseInput load(const std::string& path, int elements) {
  auto c = rotoropt::input::read_case(path);
  if (elements > 0) c = rotoropt::input::with_elements(c, elements);
  return c;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"rotoropt: aeroelastic analysis and optimization of helicopter rotor blades"};
  app.require_subcommand(1);
  std::string case_path, json_path;
  int elements = 0, count = 12;

  auto* modes = app.add_subcommand(
      "modes", "rotating natural frequencies and mode labels (Eq. 5), autorotational inertia");
  modes->add_option("case", case_path, "case file (TOML)")->required();
  modes->add_option("--elements", elements, "re-mesh with N equal elements");
  modes->add_option("--json", json_path, "write JSON results to PATH, or '-' for standard output");
  modes->add_option("--count", count, "number of modes to list (at least 10)");

  auto* analyze =
      app.add_subcommand("analyze", "trimmed periodic response, 4/rev hub loads and objective (Eq. 22)");
  analyze->add_option("case", case_path, "case file (TOML)")->required();
  analyze->add_option("--elements", elements, "re-mesh with N equal elements");
  analyze->add_option("--json", json_path, "write JSON results to PATH, or '-' for standard output");
  bool no_stability = false;
  analyze->add_flag("--no-stability", no_stability, "skip the Floquet stability analysis");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : 2;
  }
  try {
    if (modes->parsed())
      rotoropt::commands::emit(rotoropt::commands::modes(load(case_path, elements), count), json_path);
    if (analyze->parsed())
      rotoropt::commands::emit(rotoropt::commands::analyze(load(case_path, elements), !no_stability),
                               json_path);
    return 0;
  } catch (const rotoropt::InputError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 2;
  } catch (const rotoropt::ConvergenceError& e) {
    std::cerr << "not converged: " << e.what() << "\n";
    return 3;
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 1;
  }
}
