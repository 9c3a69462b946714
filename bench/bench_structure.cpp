// Structure stage: assembly of K and M plus the rotating eigen-solution (Eq. 5) with labelling.
#include <benchmark/benchmark.h>

#include "rotoropt/input/case_input.hpp"
#include "rotoropt/input/remesh.hpp"
#include "rotoropt/section/design.hpp"
#include "rotoropt/structure/modes.hpp"

using namespace rotoropt;

namespace {
struct Setup {
  structure::BladeMesh mesh;
  section::SectionModel model;
  Eigen::VectorXd D;
};
// The generic blade re-meshed with `elements` equal elements, at its initial design.
Setup setup(int elements) {
  const auto c = input::with_elements(input::read_case(ROTOROPT_SOURCE_DIR "/cases/generic.toml"), elements);
  return {structure::make_blade_mesh(c), section::make_section_model(c), section::initial_design(c)};
}
}  // namespace

static void BM_AssembleAndModes(benchmark::State& state) {
  const auto [mesh, model, D] = setup(int(state.range(0)));
  for (auto _ : state) {
    const auto sec = section::element_sections<double>(model, D);
    auto r = structure::analyze_structure(mesh, sec);
    benchmark::DoNotOptimize(r.modes.omega2.data());
  }
}
BENCHMARK(BM_AssembleAndModes)->Arg(5)->Arg(20)->Unit(benchmark::kMicrosecond);

static void BM_AssembleOnly(benchmark::State& state) {
  const auto [mesh, model, D] = setup(int(state.range(0)));
  for (auto _ : state) {
    auto sm = structure::assemble_structure<double>(mesh, section::element_sections<double>(model, D));
    benchmark::DoNotOptimize(sm.K.data());
  }
}
BENCHMARK(BM_AssembleOnly)->Arg(5)->Arg(20)->Unit(benchmark::kMicrosecond);
