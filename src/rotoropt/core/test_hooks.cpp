#include "rotoropt/core/test_hooks.hpp"

#include <fmt/format.h>

#include <cmath>
#include <cstdlib>
#include <stdexcept>

namespace rotoropt {

namespace {

std::optional<GradientPerturbation> read_perturbation() {
  const char* env = std::getenv("ROTOROPT_TEST_PERTURB_GRADIENT");
  if (!env || !*env) return std::nullopt;
  const std::string text(env);
  const std::size_t colon = text.rfind(':');
  char* end = nullptr;
  const std::string number = colon == std::string::npos ? "" : text.substr(colon + 1);
  const double relative = std::strtod(number.c_str(), &end);
  if (number.empty() || end != number.c_str() + number.size() || !std::isfinite(relative))
    throw std::invalid_argument(fmt::format(
        "ROTOROPT_TEST_PERTURB_GRADIENT: expected <function>:<relative>, got \"{}\" (test-only hook)", text));
  return GradientPerturbation{text.substr(0, colon), relative};
}

TestHooks read_hooks() {
  TestHooks h;
  h.perturb_gradient = read_perturbation();
  if (const char* env = std::getenv("ROTOROPT_TEST_KILL_AFTER_ANALYSES"))
    h.kill_after_analyses = std::atoi(env);
  return h;
}

}  // namespace

const TestHooks& test_hooks() {
  static const TestHooks hooks = read_hooks();
  return hooks;
}

}  // namespace rotoropt
