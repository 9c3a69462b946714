// libFuzzer target: the case loader and the `modes` stage (issue 8 item 5). Any input must either
// be refused as bad input (InputError) or give finite modes, or report a convergence failure; any
// other exception, a crash, a sanitizer report, a hang or runaway memory is a finding.
#include <cstddef>
#include <cstdint>
#include <string>

#include "rotoropt/commands/commands.hpp"
#include "rotoropt/core/errors.hpp"
#include "rotoropt/core/output.hpp"
#include "rotoropt/input/case_input.hpp"
#include "rotoropt/input/plausibility.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  rotoropt::input::CaseInput c;
  try {
    c = rotoropt::input::parse_case(text, "fuzz.toml");
  } catch (const rotoropt::InputError&) {
    return 0;  // refused: the expected outcome for most inputs
  }
  // Large meshes add no coverage and run 30 times slower instrumented (50 elements: 10 s); the
  // hostile-input test runs them through the Release program instead.
  if (rotoropt::input::estimate_size(c).modes_seconds > 0.01) return 0;
  try {
    const rotoropt::commands::Report r = rotoropt::commands::modes(c, 12);
    rotoropt::require_finite(r.json);  // throws (a finding) on NaN in the results
    (void)rotoropt::format_number(r.json["autorotation_inertia"].get<double>(), 5);
  } catch (const rotoropt::ConvergenceError&) {
  }
  return 0;
}
