// One full trimmed analysis (structure, modes, coupled response + propulsive trim, hub loads).
#include <benchmark/benchmark.h>

#include "rotoropt/hubloads/hub_loads.hpp"
#include "rotoropt/input/case_input.hpp"
#include "rotoropt/pipeline/analysis.hpp"
#include "rotoropt/response/periodic_response.hpp"
#include "rotoropt/section/design.hpp"

using namespace rotoropt;

static void BM_TrimmedAnalysis(benchmark::State& state, const char* file, bool keep_tangent, int modes = 0) {
  auto c = input::read_case(std::string(ROTOROPT_SOURCE_DIR "/cases/") + file);
  if (modes > 0) c.analysis.modes = modes;
  for (auto _ : state) {
    const pipeline::Analysis a = pipeline::run(c, {true, false, keep_tangent});
    benchmark::DoNotOptimize(a.hub->objective);
  }
}
// As `rotoropt analyze` runs it (no tangent kept), and with the exact tangent at the solution kept
// and factorized for the sensitivity stage.
BENCHMARK_CAPTURE(BM_TrimmedAnalysis, generic, "generic.toml", false)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_TrimmedAnalysis, boxbeam, "boxbeam.toml", false)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_TrimmedAnalysis, boxbeam_with_tangent, "boxbeam.toml", true)
    ->Unit(benchmark::kMillisecond);
// The paper's 8-mode basis instead of the default 12.
BENCHMARK_CAPTURE(BM_TrimmedAnalysis, boxbeam_8_modes, "boxbeam.toml", false, 8)
    ->Unit(benchmark::kMillisecond);

// One evaluation of the coupled residual with its tangent (the Newton step's cost driver).
static void BM_CoupledTangent(benchmark::State& state) {
  const auto c = input::read_case(ROTOROPT_SOURCE_DIR "/cases/boxbeam.toml");
  const auto mesh = structure::make_blade_mesh(c);
  const auto sec =
      section::element_sections<double>(section::make_section_model(c), section::initial_design(c));
  const auto st = structure::analyze_structure(mesh, sec);
  const auto model = response::make_blade_model(c, mesh, st, sec, c.analysis.modes);
  const auto settings = response::make_response_settings(c);
  const int n = model.basis.modes * settings.time.nodes() + 6;
  const Eigen::VectorXd z = Eigen::VectorXd::Constant(n, 1e-3);
  for (auto _ : state) {
    auto sys = response::coupled_system(model, response::make_vehicle_model(c), settings.time, z,
                                        response::initial_trim(c), true);
    benchmark::DoNotOptimize(sys.jacobian.data());
  }
}
BENCHMARK(BM_CoupledTangent)->Unit(benchmark::kMillisecond);

// A trimmed analysis at a slightly perturbed design (m_ns of the root element +1e-3), from a cold
// start and warm-started from the converged baseline (states, controls, the baseline's factorized
// tangent as the modified-Newton matrix), with the Problem built once: the finite-difference
// sensitivities' per-variable cost.
static void BM_PerturbedAnalysis(benchmark::State& state, bool warm) {
  const auto c = input::read_case(ROTOROPT_SOURCE_DIR "/cases/boxbeam.toml");
  const pipeline::Problem p = pipeline::make_problem(c);
  const Eigen::VectorXd D0 = section::initial_design(c);
  const pipeline::WarmStart w = pipeline::warm_start(pipeline::run(p, D0, {true, false, true}));
  Eigen::VectorXd D1 = D0;
  D1[0] += 1e-3;
  for (auto _ : state) {
    const pipeline::Analysis a = pipeline::run(p, D1, {true, false, false}, warm ? &w : nullptr);
    benchmark::DoNotOptimize(a.hub->objective);
  }
}
BENCHMARK_CAPTURE(BM_PerturbedAnalysis, cold, false)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_PerturbedAnalysis, warm, true)->Unit(benchmark::kMillisecond);
