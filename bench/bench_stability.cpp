// Floquet stability about a converged trimmed response (box-beam baseline): transition matrix by
// the fourth-order Magnus method and the eigen-analysis with mode identification.
#include <benchmark/benchmark.h>

#include "rotoropt/input/case_input.hpp"
#include "rotoropt/pipeline/analysis.hpp"
#include "rotoropt/response/periodic_response.hpp"
#include "rotoropt/section/design.hpp"
#include "rotoropt/stability/floquet.hpp"

using namespace rotoropt;

static void BM_FloquetStability(benchmark::State& state) {
  const auto c = input::read_case(ROTOROPT_SOURCE_DIR "/cases/boxbeam.toml");
  const pipeline::Analysis a = pipeline::run(c, {true, false});
  const int steps = static_cast<int>(state.range(0));
  for (auto _ : state) {
    const stability::PerturbationModel pm(*a.blade, a.mesh, a.structure.modes, *a.response, 6);
    auto f = stability::floquet_stability(pm, {6, steps});
    benchmark::DoNotOptimize(f.roots.data());
  }
}
BENCHMARK(BM_FloquetStability)->Arg(32)->Arg(64)->Unit(benchmark::kMillisecond);
