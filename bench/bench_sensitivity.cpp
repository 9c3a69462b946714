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

// The Fréchet derivative of the exponential for k = 12 directions of an n = 51 Ω (the Pitt–Peters
// multiblade system's size, 12 roots): the block exponential per direction (first argument 0) against
// the batched Padé form sharing the per-Ω work (1); second argument ‖Ω‖₁ (3: degree 13, s = 0; 10: s = 1).
#include <random>

#include "rotoropt/sensitivity/magnus_sensitivity.hpp"
static void BM_ExpFrechet(benchmark::State& state) {
  constexpr int n = 51, k = 12;
  std::mt19937 rng(3);
  std::normal_distribution<double> d(0.0, 1.0);
  const auto random = [&](double norm) {
    Eigen::MatrixXd X = Eigen::MatrixXd::NullaryExpr(n, n, [&] { return d(rng); });
    return Eigen::MatrixXd(X * (norm / X.cwiseAbs().colwise().sum().maxCoeff()));
  };
  const Eigen::MatrixXd Omega = random(static_cast<double>(state.range(1)));
  std::vector<Eigen::MatrixXd> E;
  for (int i = 0; i < k; ++i) E.push_back(random(1.0));
  for (auto _ : state) {
    if (state.range(0) == 0) {
      for (const Eigen::MatrixXd& e : E)
        benchmark::DoNotOptimize(sensitivity::exp_frechet(Omega, e).frechet.data());
    } else {
      const auto L = sensitivity::exp_frechet_many(Omega, E);
      benchmark::DoNotOptimize(L.data());
    }
  }
}
BENCHMARK(BM_ExpFrechet)
    ->Args({0, 3})
    ->Args({1, 3})
    ->Args({0, 10})
    ->Args({1, 10})
    ->Unit(benchmark::kMillisecond);
