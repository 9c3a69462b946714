// Design sensitivities of the box beam (cases/boxbeam.toml) by `evaluate`, as the optimizer calls it:
// forward finite differences against the direct method, at 5 design variables (m_ns on every element)
// and 30 (all six on every element), once for the response functions (objective, 4/rev hub loads,
// trim, frequencies, autorotation) and once for all functions with the Floquet roots. Each timing
// includes the baseline analysis (as in the paper's Fig. 2 comparison).
#include <benchmark/benchmark.h>

#include <stdexcept>

#include "rotoropt/input/case_input.hpp"
#include "rotoropt/pipeline/analysis.hpp"
#include "rotoropt/section/design_space.hpp"
#include "rotoropt/sensitivity/functions.hpp"
#include "rotoropt/sensitivity/sensitivity.hpp"

using namespace rotoropt;

namespace {

input::CaseInput boxbeam(int variables) {
  input::CaseInput c = input::read_case(ROTOROPT_SOURCE_DIR "/cases/boxbeam.toml");
  if (variables == 30) return c;  // no [design_variables]: all six on the 5 elements
  if (variables != 5) throw std::invalid_argument("bench_sensitivity: 5 or 30 variables");
  input::DesignVariablesInput& dv = c.design_variables;
  dv.given = true;
  dv.variables = {0};  // m_ns
  dv.elements = {1, 2, 3, 4, 5};
  dv.elements_given = true;
  dv.mesh_elements = c.blade.elements;
  dv.lower = input::default_lower_bounds(c.blade.section);
  dv.upper = input::default_upper_bounds(c.blade.section);
  return c;
}

}  // namespace

static void BM_Sensitivity(benchmark::State& state, sensitivity::Method method, int variables, bool roots) {
  const input::CaseInput c = boxbeam(variables);
  const pipeline::Problem problem = pipeline::make_problem(c);
  const section::DesignSpace space(c, problem.section_model);
  sensitivity::SensitivityOptions options;
  options.method = method;
  if (!roots)  // the response functions: every name but the Floquet roots
    options.functions =
        sensitivity::function_names(pipeline::run(problem, space.D0(), {true, false, false}), false);
  int analyses = 0;
  for (auto _ : state) {
    try {
      const sensitivity::Sensitivity s = sensitivity::evaluate(problem, space, space.x0(), options);
      benchmark::DoNotOptimize(s.gradient.data());
      analyses = s.analyses;
    } catch (const std::logic_error& e) {  // the direct method before it is built
      state.SkipWithError(e.what());
      break;
    }
  }
  state.counters["analyses"] = analyses;
}

using sensitivity::Method;
BENCHMARK_CAPTURE(BM_Sensitivity, fd_5_response, Method::fd, 5, false)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Sensitivity, fd_30_response, Method::fd, 30, false)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Sensitivity, fd_5_all, Method::fd, 5, true)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Sensitivity, fd_30_all, Method::fd, 30, true)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Sensitivity, direct_5_response, Method::direct, 5, false)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Sensitivity, direct_30_response, Method::direct, 30, false)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Sensitivity, direct_5_all, Method::direct, 5, true)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Sensitivity, direct_30_all, Method::direct, 30, true)->Unit(benchmark::kMillisecond);
