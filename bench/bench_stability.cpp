// Floquet stability about a converged trimmed response (box-beam baseline): transition matrix by
// the fourth-order Magnus method and the eigen-analysis with mode identification.
#include <benchmark/benchmark.h>

#include "rotoropt/input/case_input.hpp"
#include "rotoropt/response/periodic_response.hpp"
#include "rotoropt/section/design.hpp"
#include "rotoropt/stability/floquet.hpp"

using namespace rotoropt;

static void BM_FloquetStability(benchmark::State& state) {
  const auto c = input::read_case(ROTOROPT_SOURCE_DIR "/cases/boxbeam.toml");
  const auto mesh = structure::make_blade_mesh(c);
  const auto sec =
      section::element_sections<double>(section::make_section_model(c), section::initial_design(c));
  const auto st = structure::analyze_structure(mesh, sec);
  const auto model = response::make_blade_model(c, mesh, st, sec, c.analysis.modes);
  const auto r = response::solve_periodic_response(
      model, response::make_vehicle_model(c), response::initial_trim(c), response::make_response_settings(c));
  const int steps = static_cast<int>(state.range(0));
  for (auto _ : state) {
    const stability::PerturbationModel pm(model, mesh, st.modes, r, 6);
    auto f = stability::floquet_stability(pm, {6, steps});
    benchmark::DoNotOptimize(f.roots.data());
  }
}
BENCHMARK(BM_FloquetStability)->Arg(32)->Arg(64)->Unit(benchmark::kMillisecond);
