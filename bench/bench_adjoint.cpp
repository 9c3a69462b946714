// The adjoint method against the direct method, gradients alone (the baseline analysis
// with its kept tangent is set up outside the timing), and the analysis they are measured against:
//   - the box beam (cases/boxbeam.toml, 30 variables): the optimizer's functions of the paper's
//     problem (objective, α and ω of 1L, 1F, 1T, autorotation) against one trimmed analysis with
//     stability;
//   - the 50-element generic blade (cases/generic-fine.toml, 300 variables): the same functions over
//     30, 100 and 300 variables, adjoint and direct (the crossover).
#include <benchmark/benchmark.h>

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "rotoropt/input/case_input.hpp"
#include "rotoropt/pipeline/analysis.hpp"
#include "rotoropt/section/design.hpp"
#include "rotoropt/sensitivity/adjoint.hpp"
#include "rotoropt/sensitivity/direct.hpp"

using namespace rotoropt;

namespace {

const std::vector<std::string> kPaperFunctions = {"objective", "alpha_1L", "alpha_1F", "alpha_1T",
                                                  "omega_1L",  "omega_1F", "omega_1T", "autorotation"};

struct Baseline {
  pipeline::Problem problem;
  pipeline::Analysis analysis;
};

// One baseline per case file, analysed once (with stability and the kept tangent).
const Baseline& baseline(const std::string& rel) {
  static std::map<std::string, std::unique_ptr<Baseline>> cache;
  auto& slot = cache[rel];
  if (!slot) {
    const input::CaseInput c = input::read_case(ROTOROPT_SOURCE_DIR "/" + rel);
    pipeline::Problem problem = pipeline::make_problem(c);
    pipeline::Analysis a = pipeline::run(problem, section::initial_design(c), {true, true, true});
    slot = std::make_unique<Baseline>(Baseline{std::move(problem), std::move(a)});
  }
  return *slot;
}

// The first `count` design variables, spread evenly over D (every element's kinds alike).
std::vector<int> spread(int count, int total) {
  std::vector<int> v;
  for (int k = 0; k < count; ++k) v.push_back(static_cast<int>(static_cast<long>(k) * total / count));
  return v;
}

}  // namespace

static void BM_AnalysisWithStability(benchmark::State& state, const char* rel) {
  const Baseline& b = baseline(rel);
  for (auto _ : state) {
    const pipeline::Analysis a = pipeline::run(b.problem, b.analysis.design, {true, true, true});
    benchmark::DoNotOptimize(a.stability->roots.data());
  }
}
BENCHMARK_CAPTURE(BM_AnalysisWithStability, boxbeam, "cases/boxbeam.toml")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_AnalysisWithStability, generic_fine, "cases/generic-fine.toml")
    ->Unit(benchmark::kMillisecond);

static void BM_Gradient(benchmark::State& state, const char* rel, bool adjoint) {
  const Baseline& b = baseline(rel);
  const std::vector<int> vars =
      spread(static_cast<int>(state.range(0)), static_cast<int>(b.analysis.design.size()));
  for (auto _ : state) {
    std::vector<std::pair<std::string, double>> timing;
    const Eigen::MatrixXd g =
        adjoint ? sensitivity::adjoint_gradient(b.problem, b.analysis, vars, kPaperFunctions, timing)
                : sensitivity::direct_gradient(b.problem, b.analysis, vars, kPaperFunctions, timing);
    benchmark::DoNotOptimize(g.data());
  }
}
BENCHMARK_CAPTURE(BM_Gradient, adjoint_boxbeam, "cases/boxbeam.toml", true)
    ->Arg(30)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Gradient, direct_boxbeam, "cases/boxbeam.toml", false)
    ->Arg(30)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Gradient, adjoint_generic_fine, "cases/generic-fine.toml", true)
    ->Arg(30)
    ->Arg(100)
    ->Arg(300)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Gradient, direct_generic_fine, "cases/generic-fine.toml", false)
    ->Arg(30)
    ->Arg(100)
    ->Arg(300)
    ->Unit(benchmark::kMillisecond);
