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

// The eigen-solution alone, by candidate, on the generic blade with k_A = 0
// (the stiffness-parameter study). K and M are the symmetric parts that rotating_modes solves with.
#include <Eigen/Eigenvalues>
#ifdef ROTOROPT_BENCH_LAPACKE  // liblapacke-dev + libopenblas-serial-dev (CMakeLists.txt)
#include <lapacke.h>
#endif
#if __has_include(<Spectra/SymGEigsShiftSolver.h>)  // libspectra-dev: measured for the record only
#define ROTOROPT_BENCH_SPECTRA 1
#include <Spectra/MatOp/DenseSymMatProd.h>
#include <Spectra/MatOp/SymShiftInvert.h>
#include <Spectra/SymGEigsShiftSolver.h>
#endif

namespace {
struct KM {
  structure::BladeMesh mesh;
  Eigen::MatrixXd K, M;
};
KM km_ka0(int elements) {
  auto c = input::with_elements(input::read_case(ROTOROPT_SOURCE_DIR "/cases/generic.toml"), elements);
  c.blade.properties.kA.values.assign(c.blade.properties.kA.values.size(), 0.0);
  const auto mesh = structure::make_blade_mesh(c);
  const auto sm = structure::assemble_structure<double>(
      mesh, section::element_sections<double>(section::make_section_model(c), section::initial_design(c)));
  return {mesh, 0.5 * (sm.K + sm.K.transpose()), 0.5 * (sm.M + sm.M.transpose())};
}
}  // namespace

// Today's all-modes solve: Eigen's Cholesky + tridiagonal QR.
static void BM_Eig_EigenGSAES(benchmark::State& state) {
  const auto p = km_ka0(int(state.range(0)));
  for (auto _ : state) {
    Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> es(p.K, p.M,
                                                                 Eigen::ComputeEigenvectors | Eigen::Ax_lBx);
    benchmark::DoNotOptimize(es.eigenvalues().data());
  }
  state.counters["n"] = double(p.K.rows());
}
BENCHMARK(BM_Eig_EigenGSAES)->Arg(20)->Arg(50)->Unit(benchmark::kMicrosecond);

#ifdef ROTOROPT_BENCH_LAPACKE
// LAPACK all modes: dsygv (QR), dsygvd (divide and conquer), through LAPACKE (OpenBLAS' LAPACK).
static void BM_Eig_LapackDsygv(benchmark::State& state) {
  const auto p = km_ka0(int(state.range(0)));
  const lapack_int n = static_cast<lapack_int>(p.K.rows());
  Eigen::VectorXd w(n);
  for (auto _ : state) {
    Eigen::MatrixXd A = p.K, B = p.M;
    const lapack_int info =
        LAPACKE_dsygv(LAPACK_COL_MAJOR, 1, 'V', 'L', n, A.data(), n, B.data(), n, w.data());
    if (info != 0) state.SkipWithError("dsygv failed");
    benchmark::DoNotOptimize(A.data());
  }
}
BENCHMARK(BM_Eig_LapackDsygv)->Arg(20)->Arg(50)->Unit(benchmark::kMicrosecond);

static void BM_Eig_LapackDsygvd(benchmark::State& state) {
  const auto p = km_ka0(int(state.range(0)));
  const lapack_int n = static_cast<lapack_int>(p.K.rows());
  Eigen::VectorXd w(n);
  for (auto _ : state) {
    Eigen::MatrixXd A = p.K, B = p.M;
    const lapack_int info =
        LAPACKE_dsygvd(LAPACK_COL_MAJOR, 1, 'V', 'L', n, A.data(), n, B.data(), n, w.data());
    if (info != 0) state.SkipWithError("dsygvd failed");
    benchmark::DoNotOptimize(A.data());
  }
}
BENCHMARK(BM_Eig_LapackDsygvd)->Arg(20)->Arg(50)->Unit(benchmark::kMicrosecond);

// LAPACK, the lowest state.range(1) modes only: dsygvx (bisection + inverse iteration).
static void BM_Eig_LapackDsygvxFew(benchmark::State& state) {
  const auto p = km_ka0(int(state.range(0)));
  const lapack_int n = static_cast<lapack_int>(p.K.rows()), nev = static_cast<lapack_int>(state.range(1));
  Eigen::VectorXd w(n);
  Eigen::MatrixXd Z(n, nev);
  std::vector<lapack_int> ifail(n);
  for (auto _ : state) {
    Eigen::MatrixXd A = p.K, B = p.M;
    lapack_int found = 0;
    const lapack_int info =
        LAPACKE_dsygvx(LAPACK_COL_MAJOR, 1, 'V', 'I', 'L', n, A.data(), n, B.data(), n, 0.0, 0.0, 1, nev, 0.0,
                       &found, w.data(), Z.data(), n, ifail.data());
    if (info != 0) state.SkipWithError("dsygvx failed");
    benchmark::DoNotOptimize(Z.data());
  }
}
BENCHMARK(BM_Eig_LapackDsygvxFew)->Args({20, 12})->Args({50, 12})->Unit(benchmark::kMicrosecond);
#endif

#ifdef ROTOROPT_BENCH_SPECTRA
// Spectra, the lowest state.range(1) modes only: shift-invert about σ = -1 (below the lowest ω²).
static void BM_Eig_SpectraFew(benchmark::State& state) {
  const auto p = km_ka0(int(state.range(0)));
  const int nev = int(state.range(1));
  const int ncv = std::min<int>(int(p.K.rows()), 2 * nev + 1);
  for (auto _ : state) {
    using Op = Spectra::SymShiftInvert<double, Eigen::Dense, Eigen::Dense>;
    using BOp = Spectra::DenseSymMatProd<double>;
    Op op(p.K, p.M);
    BOp bop(p.M);
    Spectra::SymGEigsShiftSolver<Op, BOp, Spectra::GEigsMode::ShiftInvert> es(op, bop, nev, ncv, -1.0);
    es.init();
    es.compute(Spectra::SortRule::LargestMagn, 1000, 1e-12);
    if (es.info() != Spectra::CompInfo::Successful) state.SkipWithError("spectra failed");
    benchmark::DoNotOptimize(es.eigenvalues().data());
  }
}
BENCHMARK(BM_Eig_SpectraFew)->Args({20, 12})->Args({50, 12})->Unit(benchmark::kMicrosecond);
#endif

// The whole rotating_modes (eigen-solution + uncoupled families + labelling + energies), k_A = 0.
static void BM_RotatingModes(benchmark::State& state) {
  auto c =
      input::with_elements(input::read_case(ROTOROPT_SOURCE_DIR "/cases/generic.toml"), int(state.range(0)));
  c.blade.properties.kA.values.assign(c.blade.properties.kA.values.size(), 0.0);
  const auto mesh = structure::make_blade_mesh(c);
  const auto sm = structure::assemble_structure<double>(
      mesh, section::element_sections<double>(section::make_section_model(c), section::initial_design(c)));
  for (auto _ : state) {
    auto m = structure::rotating_modes(mesh, sm);
    benchmark::DoNotOptimize(m.omega2.data());
  }
}
BENCHMARK(BM_RotatingModes)->Arg(20)->Arg(50)->Unit(benchmark::kMicrosecond);
