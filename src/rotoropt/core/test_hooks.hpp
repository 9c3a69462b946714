// TEST-ONLY hooks: the one seam through which the tests reach into production paths. Nothing here is
// for users; the variables are read from the environment once, on first use, by test_hooks().
//
//   ROTOROPT_TEST_PERTURB_GRADIENT=<function>:<relative>  `rotoropt sensitivity` multiplies that
//       function's gradient by 1 + relative before --check, so that a test can make the check fail.
//   ROTOROPT_TEST_KILL_AFTER_ANALYSES=<N>  `rotoropt optimize` kills itself (SIGKILL) once N new
//       analyses are recorded, so that a test can resume an interrupted run.
#pragma once

#include <optional>
#include <string>

namespace rotoropt {

struct GradientPerturbation {
  std::string function;
  double relative = 0.0;
};

struct TestHooks {
  // std::invalid_argument (a bug in the test, exit 1) if the variable is set but malformed.
  std::optional<GradientPerturbation> perturb_gradient;
  int kill_after_analyses = -1;  // -1: never
};

// The hooks as the environment set them when first called.
const TestHooks& test_hooks();

}  // namespace rotoropt
