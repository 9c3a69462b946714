// Structure stage: assembly of K and M plus the rotating eigen-solution (Eq. 5) with labelling.
#include <benchmark/benchmark.h>

#include "rotoropt/input/case_input.hpp"
#include "rotoropt/input/remesh.hpp"
#include "rotoropt/section/design.hpp"
#include "rotoropt/structure/modes.hpp"

using namespace rotoropt;

static void BM_AssembleAndModes(benchmark::State& state) {
  const auto c =
      input::with_elements(input::read_case(ROTOROPT_SOURCE_DIR "/cases/generic.toml"), int(state.range(0)));
  const auto mesh = structure::make_blade_mesh(c);
  const auto model = section::make_section_model(c);
  const Eigen::VectorXd D = section::initial_design(c);
  for (auto _ : state) {
    const auto sec = section::element_sections<double>(model, D);
    auto r = structure::analyze_structure(mesh, sec);
    benchmark::DoNotOptimize(r.modes.omega2.data());
  }
}
BENCHMARK(BM_AssembleAndModes)->Arg(5)->Arg(20)->Unit(benchmark::kMicrosecond);

static void BM_AssembleOnly(benchmark::State& state) {
  const auto c =
      input::with_elements(input::read_case(ROTOROPT_SOURCE_DIR "/cases/generic.toml"), int(state.range(0)));
  const auto mesh = structure::make_blade_mesh(c);
  const auto model = section::make_section_model(c);
  const Eigen::VectorXd D = section::initial_design(c);
  for (auto _ : state) {
    auto sm = structure::assemble_structure<double>(mesh, section::element_sections<double>(model, D));
    benchmark::DoNotOptimize(sm.K.data());
  }
}
BENCHMARK(BM_AssembleOnly)->Arg(5)->Arg(20)->Unit(benchmark::kMicrosecond);
