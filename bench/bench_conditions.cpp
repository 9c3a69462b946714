// Several flight conditions of one design on threads (sensitivity/condition_points.hpp): the analysis
// with stability and the gradients of the multi-point case's functions at 2 conditions (cruise, mu 0.3,
// and high speed, mu 0.35, of cases/boxbeam-multipoint.toml), at 1 and at 2 threads. Wall time (the
// threads' work is not on the benchmark's thread).
#include <benchmark/benchmark.h>

#include <string>
#include <vector>

#include "rotoropt/input/case_input.hpp"
#include "rotoropt/section/design_space.hpp"
#include "rotoropt/sensitivity/condition_points.hpp"

using namespace rotoropt;

static void BM_TwoConditionsWithGradients(benchmark::State& state) {
  input::CaseInput c = input::read_case(ROTOROPT_SOURCE_DIR "/cases/boxbeam-multipoint.toml");
  std::vector<input::FlightConditionInput> two;
  for (const auto& fc : c.conditions)
    if (fc.name == "cruise" || fc.name == "high_speed") two.push_back(fc);
  c.conditions = two;
  c.optimization.stability.clear();
  const sensitivity::ConditionProblems problems = sensitivity::make_condition_problems(c);
  const section::DesignSpace space(c, problems.conditions[0].problem.section_model);
  const std::vector<std::string> functions = {
      "objective",           "objective@cruise", "objective@high_speed", "alpha_1L@cruise",
      "alpha_1F@cruise",     "alpha_1T@cruise",  "alpha_2L@cruise",      "alpha_1L@high_speed",
      "alpha_2L@high_speed", "omega_1L@cruise",  "omega_1F@cruise",      "autorotation@cruise"};
  const int threads = static_cast<int>(state.range(0));
  for (auto _ : state) {
    sensitivity::ConditionPoints points(problems, space, space.x0(), true, threads);
    const auto ids = points.function_ids(functions);
    const sensitivity::Gradients g = points.gradients(ids, sensitivity::Method::automatic);
    benchmark::DoNotOptimize(g.gradient.data());
  }
}
BENCHMARK(BM_TwoConditionsWithGradients)->Arg(1)->Arg(2)->UseRealTime()->Unit(benchmark::kMillisecond);
