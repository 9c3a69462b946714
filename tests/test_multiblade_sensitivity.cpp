// Direct and adjoint sensitivities of the multiblade roots against fourth-order central differences
// of the multiblade stage itself (independent of the response solve): g(t) = the multiblade roots of
// the perturbation model rebuilt at D + t e_j about the base state (harmonics + t dH, controls + t du,
// inflow unknowns + t dx) for fixed arbitrary dH, du, dx, as the pipeline builds it (pipeline/analysis.cpp),
// with the Pitt–Peters inflow states (dense path) and quasi-steady (blockwise path; there α of every
// multiblade root of a mode equals the blade-frame α, and so must its derivative).
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>

#include "rotoropt/input/case_input.hpp"
#include "rotoropt/pipeline/analysis.hpp"
#include "rotoropt/section/design.hpp"
#include "rotoropt/sensitivity/floquet_sensitivity.hpp"
#include "rotoropt/sensitivity/model_adjoint.hpp"
#include "rotoropt/sensitivity/multiblade_adjoint.hpp"
#include "rotoropt/sensitivity/multiblade_sensitivity.hpp"
#include "rotoropt/sensitivity/residual_sensitivity.hpp"
#include "rotoropt/sensitivity/structure_sensitivity.hpp"
#include "rotoropt/stability/dynamic_inflow.hpp"
#include "rotoropt/stability/multiblade.hpp"
#include "test_support.hpp"

using namespace rotoropt;

namespace {

struct Stage {
  std::unique_ptr<stability::PerturbationModel> pm;
  stability::FloquetResult blade;
  stability::MultibladeResult mb;
  std::optional<stability::InflowBase> base;
};

struct FdCase {
  input::CaseInput c;
  pipeline::Analysis a;
  stability::StabilitySettings ss;
  std::vector<int> vars;
  Eigen::MatrixXd dH;
  Eigen::Matrix<double, 5, 1> du;
  Eigen::VectorXd dx;
  double step = 1e-3;
};

// The stage at design D + t e_j and base state + t (dH, du, dx), as pipeline/analysis.cpp builds it.
Stage stage_at(const FdCase& s, int j, double t) {
  const auto mesh = structure::make_blade_mesh(s.c);
  const auto sm = section::make_section_model(s.c);
  Eigen::VectorXd D = section::initial_design(s.c);
  if (j >= 0) D[j] += t;
  const auto sec = section::element_sections<double>(sm, D);
  const auto st = structure::analyze_structure(mesh, sec);
  const auto model = response::make_blade_model(s.c, mesh, st, sec, s.c.analysis.modes);
  response::PeriodicResponse r = *s.a.response;
  // The response modes' signs aligned with the base design's (the harmonics' rows).
  const auto sec0 = section::element_sections<double>(sm, section::initial_design(s.c));
  const auto st0 = structure::analyze_structure(mesh, sec0);
  const auto model0 = response::make_blade_model(s.c, mesh, st0, sec0, s.c.analysis.modes);
  const Eigen::MatrixXd phi0 = response::basis_shapes(st0.modes, model0.basis);
  const Eigen::MatrixXd phik = response::basis_shapes(st.modes, model.basis);
  Eigen::VectorXd sr(r.harmonics.rows());
  for (int a = 0; a < sr.size(); ++a)
    sr[a] = phik.col(a).dot(st0.matrices.M * phi0.col(a)) < 0.0 ? -1.0 : 1.0;
  r.harmonics = sr.asDiagonal() * (r.harmonics + t * s.dH);
  r.trim.theta0 += t * s.du[0], r.trim.theta1c += t * s.du[1], r.trim.theta1s += t * s.du[2];
  r.trim.lambda += t * s.du[3], r.trim.alpha_s += t * s.du[4];
  if (r.inflow.size() != 0) r.inflow += t * s.dx;
  Stage out;
  out.pm = std::make_unique<stability::PerturbationModel>(model, mesh, st.modes, r, s.ss.modes);
  if (s.c.aero->inflow == input::InflowModel::pitt_peters) {
    out.base = stability::inflow_base(model, r);
    stability::DynamicInflowStages dis = stability::dynamic_inflow_stages(*out.pm, *out.base, s.ss);
    stability::MagnusPropagation prop = stability::magnus_propagate(
        [&](double psi) {
          return stability::state_matrix(stability::interpolate_matrices(dis.blade.samples, psi));
        },
        s.ss.steps);
    out.blade = stability::floquet_roots(*out.pm, std::move(prop));
    out.blade.samples = std::move(dis.blade.samples);
    out.mb = stability::multiblade_stability(out.blade, {model.blades}, dis.fixed);
  } else {
    out.blade = stability::floquet_stability(*out.pm, s.ss);
    out.mb = stability::multiblade_stability(out.blade, {model.blades});
  }
  return out;
}

FdCase make_setup(input::CaseInput c) {
  FdCase s;
  s.c = c;
  s.a = pipeline::run(c, {true, false, false});
  s.ss = {c.analysis.stability_modes, c.analysis.floquet_steps, c.analysis.floquet_samples};
  const Eigen::MatrixXd& H = s.a.response->harmonics;
  const double scale = std::max(H.cwiseAbs().maxCoeff(), 1e-3);
  s.dH.resize(H.rows(), H.cols());
  for (int i = 0; i < H.rows(); ++i)
    for (int k = 0; k < H.cols(); ++k)
      s.dH(i, k) = 0.3 * scale * std::sin(1.3 * i + 0.7 * k + 0.4) / (1.0 + 0.5 * k);
  s.du << 0.01, 0.005, -0.004, 0.002, 0.003;
  if (s.a.response->inflow.size() != 0) {
    s.dx.resize(s.a.response->inflow.size());
    for (int i = 0; i < s.dx.size(); ++i) s.dx[i] = 0.002 * std::cos(0.8 * i + 0.3);
  }
  return s;
}

double inner(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return b.size() == 0 || a.size() == 0 ? 0.0 : a.cwiseProduct(b).sum();
}

// Direct and adjoint against the differences for the roots `check` (indices into mb.roots).
void check_case(const FdCase& s, const std::vector<int>& check, double tol, bool check_adjoint = true) {
  const Stage s0 = stage_at(s, -1, 0.0);
  const auto mesh = structure::make_blade_mesh(s.c);
  const auto sm = section::make_section_model(s.c);
  const Eigen::VectorXd D = section::initial_design(s.c);
  const auto sec = section::element_sections<double>(sm, D);
  const auto st = structure::analyze_structure(mesh, sec);
  const auto ss = sensitivity::structure_sensitivity(mesh, sm, D, st, 1.0, s0.pm->model().basis.index);
  const auto bms = sensitivity::blade_model_sensitivity(mesh, sm, D, st, ss, s0.pm->model(), s.vars);
  std::vector<sensitivity::BaseStateDerivative> dbase(s.vars.size());
  for (auto& d : dbase) d.dharmonics = s.dH, d.dcontrols = s.du, d.dinflow = s.dx;
  const stability::InflowBase* base = s0.base ? &*s0.base : nullptr;
  const auto t0 = std::chrono::steady_clock::now();
  const auto direct =
      sensitivity::multiblade_root_sensitivity(*s0.pm, s0.blade, s0.mb, base, s.ss, bms, dbase);
  const auto t1 = std::chrono::steady_clock::now();
  const auto adj = sensitivity::multiblade_root_adjoint(*s0.pm, s0.blade, s0.mb, base, s.ss, check);
  const auto t2 = std::chrono::steady_clock::now();
  (void)stage_at(s, -1, 0.0);
  const auto t3 = std::chrono::steady_clock::now();
  const auto ms = [](auto a, auto b) { return std::chrono::duration<double, std::milli>(b - a).count(); };
  std::printf("  direct %zu variables %.1f ms, adjoint %zu roots %.1f ms, one stage %.1f ms\n", s.vars.size(),
              ms(t0, t1), check.size(), ms(t1, t2), ms(t2, t3));
  ASSERT_EQ(direct.size(), s0.mb.roots.size());
  double worst_d = 0.0, worst_a = 0.0;
  for (std::size_t v = 0; v < s.vars.size(); ++v) {
    const int j = s.vars[v];
    const double h = s.step * std::max(std::abs(D[j]), 1.0);
    std::vector<Stage> g;
    for (double t : {2 * h, h, -h, -2 * h}) g.push_back(stage_at(s, j, t));
    for (std::size_t q = 0; q < check.size(); ++q) {
      const auto& r = s0.mb.roots[check[q]];
      double fd[2];
      for (int part = 0; part < 2; ++part) {
        double val[4];
        for (int i = 0; i < 4; ++i) {
          const auto* x = g[i].mb.find(r.label, r.multiblade, r.harmonic);
          ASSERT_NE(x, nullptr) << r.label << " " << r.multiblade;
          val[i] = part == 0 ? x->real : x->imag;
        }
        fd[part] = (-val[0] + 8 * val[1] - 8 * val[2] + val[3]) / (12 * h);
      }
      const auto& dr = direct[check[q]];
      const auto& ad = adj[q];
      const double are = sensitivity::contract(ad.model_real, bms, static_cast<int>(v)) +
                         inner(ad.harmonics_real, s.dH) + ad.controls_real.dot(s.du) +
                         (ad.inflow_real.size() ? ad.inflow_real.dot(s.dx) : 0.0);
      const double aim = sensitivity::contract(ad.model_imag, bms, static_cast<int>(v)) +
                         inner(ad.harmonics_imag, s.dH) + ad.controls_imag.dot(s.du) +
                         (ad.inflow_imag.size() ? ad.inflow_imag.dot(s.dx) : 0.0);
      const double sre = std::max(std::abs(fd[0]), 1e-3), sim = std::max(std::abs(fd[1]), 1e-3);
      const double ed = std::max(std::abs(dr.dreal[v] - fd[0]) / sre, std::abs(dr.dimag[v] - fd[1]) / sim);
      const double ea = std::max(std::abs(are - fd[0]) / sre, std::abs(aim - fd[1]) / sim);
      std::printf(
          "  D%-3d %-8s %-12s dalpha fd %+.8e direct %+.8e adjoint %+.8e | domega fd %+.8e direct %+.8e "
          "adjoint %+.8e\n",
          j, r.label.c_str(), r.multiblade.c_str(), fd[0], dr.dreal[v], are, fd[1], dr.dimag[v], aim);
      EXPECT_LT(ed, tol) << r.label << " " << r.multiblade << " D" << j;
      if (check_adjoint) {
        EXPECT_LT(ea, tol) << r.label << " " << r.multiblade << " D" << j;
      }
      worst_d = std::max(worst_d, ed), worst_a = std::max(worst_a, ea);
    }
  }
  std::printf("  worst relative error: direct %.2e, adjoint %.2e\n", worst_d, worst_a);
}

std::vector<int> named_roots(const stability::MultibladeResult& mb) {
  std::vector<int> out;
  for (std::size_t k = 0; k < mb.roots.size(); ++k) {
    const auto& r = mb.roots[k];
    if (r.label == "1L" || r.label == "1F" || r.label == "lambda0") out.push_back(static_cast<int>(k));
  }
  return out;
}

}  // namespace

TEST(MultibladeSensitivity, PittPetersMatchesCentralDifferences) {
  input::CaseInput c = input::read_case(test::source_path("cases/boxbeam.toml"));
  c.aero->inflow = input::InflowModel::pitt_peters;
  c.analysis.stability_modes = 4;
  c.analysis.floquet_steps = 32;
  c.analysis.floquet_samples = 12;
  FdCase s = make_setup(c);
  s.vars = {0, 8, 16};
  const Stage s0 = stage_at(s, -1, 0.0);
  check_case(s, named_roots(s0.mb), 1e-6);
}

TEST(MultibladeSensitivity, QuasiSteadyMatchesCentralDifferencesAndTheBladeFrame) {
  input::CaseInput c = test::articulated_generic(false);
  c.analysis.modes = 5;
  c.analysis.stability_modes = 4;
  c.analysis.floquet_steps = 32;
  c.analysis.floquet_samples = 12;
  c.analysis.stability_coordinates = input::StabilityCoordinates::multiblade;
  c.aero->inflow = input::InflowModel::uniform;
  FdCase s = make_setup(c);
  s.vars = {0, 9, 20};
  s.step = 1e-3;
  const Stage s0 = stage_at(s, -1, 0.0);
  // FD round-off limits this blade to ~2.5e-6 relative (alpha ~1e-4 per rev, h = 1e-3).
  check_case(s, named_roots(s0.mb), 5e-6);
  // α of every multiblade root of a mode is the blade-frame α: so are their derivatives.
  const auto mesh = structure::make_blade_mesh(c);
  const auto sm = section::make_section_model(c);
  const Eigen::VectorXd D = section::initial_design(c);
  const auto sec = section::element_sections<double>(sm, D);
  const auto st = structure::analyze_structure(mesh, sec);
  const auto ss = sensitivity::structure_sensitivity(mesh, sm, D, st, 1.0, s0.pm->model().basis.index);
  const auto bms = sensitivity::blade_model_sensitivity(mesh, sm, D, st, ss, s0.pm->model(), s.vars);
  std::vector<sensitivity::BaseStateDerivative> dbase(s.vars.size());
  for (auto& d : dbase) d.dharmonics = s.dH, d.dcontrols = s.du;
  const auto mbd =
      sensitivity::multiblade_root_sensitivity(*s0.pm, s0.blade, s0.mb, nullptr, s.ss, bms, dbase);
  const auto bfd = sensitivity::floquet_root_sensitivity(*s0.pm, s0.blade, bms, dbase);
  double worst = 0.0;
  for (std::size_t k = 0; k < mbd.size(); ++k)
    for (const auto& b : bfd)
      if (b.label == mbd[k].label) {
        const double e =
            (mbd[k].dreal - b.dreal).cwiseAbs().maxCoeff() / std::max(b.dreal.cwiseAbs().maxCoeff(), 1e-12);
        EXPECT_LT(e, 1e-8) << mbd[k].label << " " << mbd[k].multiblade;
        worst = std::max(worst, e);
      }
  std::printf("  multiblade dalpha vs blade frame: worst relative %.2e\n", worst);
}
