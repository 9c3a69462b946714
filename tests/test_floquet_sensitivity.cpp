// Direct sensitivities of the Floquet roots (Eq. 10-12) against fourth-order central differences of
// the whole stability stage rebuilt at D ± h: sections → structure → modes → blade model →
// perturbation model, about a base state H0 + t dH, c0 + t dc moving with the design (an arbitrary
// direction standing in for the response sensitivity). Mode shapes from the eigen-solver have
// arbitrary signs: each perturbed mode is aligned to the baseline before differencing.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <stdexcept>

#include "reference/floquet_sensitivity_reference.hpp"
#include "rotoropt/core/dual.hpp"
#include "rotoropt/input/case_input.hpp"
#include "rotoropt/pipeline/analysis.hpp"
#include "rotoropt/response/modal_residual.hpp"
#include "rotoropt/section/design.hpp"
#include "rotoropt/sensitivity/floquet_sensitivity.hpp"
#include "rotoropt/sensitivity/magnus_sensitivity.hpp"
#include "rotoropt/sensitivity/residual_sensitivity.hpp"
#include "rotoropt/sensitivity/structure_sensitivity.hpp"
#include "rotoropt/stability/floquet.hpp"
#include "test_support.hpp"

using namespace rotoropt;

namespace {

constexpr int kStabilityModes = 6;
constexpr int kSteps = 64;
const char* const kRoots[] = {"1L", "1F", "1T", "2L", "2F", "2T"};

struct Perturbed {
  std::unique_ptr<stability::PerturbationModel> pm;
  Eigen::VectorXd sign;  // ±1 per basis mode of pm.model(): shape aligned to the baseline's
};

struct StabilityCase {
  input::CaseInput c;
  structure::BladeMesh mesh;
  section::SectionModel sm;
  Eigen::VectorXd D;
  std::vector<int> variables;
  std::vector<double> step;
  std::unique_ptr<stability::PerturbationModel> pm;
  stability::FloquetResult floquet;
  sensitivity::BladeModelSensitivity bms;
  std::vector<sensitivity::BaseStateDerivative> dbase;
  std::vector<std::array<Perturbed, 4>> pert;  // t = −2h, −h, h, 2h
};

// An arbitrary change of the harmonic content and controls for variable c, of the base state's size.
sensitivity::BaseStateDerivative direction(const Eigen::MatrixXd& H, int c) {
  sensitivity::BaseStateDerivative d;
  const double scale = std::max(H.cwiseAbs().maxCoeff(), 1e-3);
  d.dharmonics.resize(H.rows(), H.cols());
  for (int i = 0; i < H.rows(); ++i)
    for (int k = 0; k < H.cols(); ++k)
      d.dharmonics(i, k) = 0.3 * scale * std::sin(1.3 * i + 0.7 * k + 0.4 + c) / (1.0 + 0.5 * k);
  d.dcontrols << 0.01, 0.005, -0.004, 0.002, 0.003;
  d.dcontrols *= 1.0 + 0.3 * std::cos(c);
  return d;
}

// Base state: a converged trimmed response (`response`) or, when null, an arbitrary one.
// `perturbed` false: no perturbed models (for the comparisons of the two implementations).
StabilityCase make_setup(const input::CaseInput& c, const std::vector<int>& variables,
                         const response::PeriodicResponse* response, double rel_step, bool perturbed = true,
                         int stability_modes = kStabilityModes) {
  StabilityCase s;
  s.c = c;
  s.mesh = structure::make_blade_mesh(c);
  s.sm = section::make_section_model(c);
  s.D = section::initial_design(c);
  s.variables = variables;
  const auto sec = section::element_sections<double>(s.sm, s.D);
  const auto st = structure::analyze_structure(s.mesh, sec);
  const auto model = response::make_blade_model(c, s.mesh, st, sec, c.analysis.modes);
  response::PeriodicResponse base;
  if (response) {
    base = *response;
  } else {
    const int m = model.basis.modes, nh = 7;
    base.harmonics.resize(m, nh);
    for (int i = 0; i < m; ++i)
      for (int k = 0; k < nh; ++k)  // amplitudes as of a forced response, ~ 1/ω²
        base.harmonics(i, k) =
            0.02 * std::cos(0.9 * i + 1.7 * k) / (1.0 + k) / std::max(1.0, std::pow(model.basis.omega[i], 2));
    base.trim.theta0 = 0.15, base.trim.theta1c = 0.03, base.trim.theta1s = -0.06, base.trim.lambda = 0.05,
    base.trim.alpha_s = 0.04;
  }
  s.pm = std::make_unique<stability::PerturbationModel>(model, s.mesh, st.modes, base, stability_modes);
  s.floquet = stability::floquet_stability(*s.pm, {stability_modes, kSteps});
  const auto& index = s.pm->model().basis.index;
  const auto ss = sensitivity::structure_sensitivity(s.mesh, s.sm, s.D, st, 1.0, index);
  s.bms = sensitivity::blade_model_sensitivity(s.mesh, s.sm, s.D, st, ss, s.pm->model(), variables);
  const Eigen::MatrixXd phi = response::basis_shapes(st.modes, s.pm->model().basis);
  const int mr = s.pm->response_modes(), m = s.pm->model().basis.modes;
  s.pert.resize(variables.size());
  for (std::size_t v = 0; v < variables.size(); ++v) {
    const int j = variables[v];
    s.dbase.push_back(direction(base.harmonics, static_cast<int>(v)));
    const double h = rel_step * std::max(std::abs(s.D[j]), 1.0);
    s.step.push_back(h);
    if (!perturbed) continue;
    const double k[4] = {-2.0, -1.0, 1.0, 2.0};
    for (int i = 0; i < 4; ++i) {
      const double t = k[i] * h;
      Eigen::VectorXd Dk = s.D;
      Dk[j] += t;
      const auto seck = section::element_sections<double>(s.sm, Dk);
      const auto stk = structure::analyze_structure(s.mesh, seck);
      const auto modelk = response::make_blade_model(c, s.mesh, stk, seck, c.analysis.modes);
      EXPECT_EQ(modelk.basis.index, model.basis.index);
      // Signs of the response modes first (the harmonics' rows), then of the extended basis.
      Eigen::MatrixXd phik = response::basis_shapes(stk.modes, modelk.basis);
      Eigen::VectorXd sr(mr);
      for (int a = 0; a < mr; ++a) sr[a] = phik.col(a).dot(st.matrices.M * phi.col(a)) < 0.0 ? -1.0 : 1.0;
      response::PeriodicResponse rk = base;
      rk.harmonics = sr.asDiagonal() * (base.harmonics + t * s.dbase[v].dharmonics);
      const auto& dc = s.dbase[v].dcontrols;
      rk.trim.theta0 += t * dc[0], rk.trim.theta1c += t * dc[1], rk.trim.theta1s += t * dc[2],
          rk.trim.lambda += t * dc[3], rk.trim.alpha_s += t * dc[4];
      Perturbed& P = s.pert[v][i];
      P.pm = std::make_unique<stability::PerturbationModel>(modelk, s.mesh, stk.modes, rk, kStabilityModes);
      EXPECT_EQ(P.pm->model().basis.index, index);
      EXPECT_EQ(P.pm->labels(), s.pm->labels());
      phik = response::basis_shapes(stk.modes, P.pm->model().basis);
      P.sign.resize(m);
      for (int a = 0; a < m; ++a) P.sign[a] = phik.col(a).dot(st.matrices.M * phi.col(a)) < 0.0 ? -1.0 : 1.0;
    }
  }
  return s;
}

double fd(const double f[4], double h) {
  return (f[0] - 8.0 * f[1] + 8.0 * f[2] - f[3]) / (12.0 * h);
}

// (1) dM, dC, dK at a few ψ against central differences of PerturbationModel::at, signs aligned.
void check_matrices(const StabilityCase& s, const std::vector<double>& psis, double tol) {
  const auto names = section::design_names(s.sm);
  const int n = s.pm->size();
  const std::vector<int>& R = s.pm->rows();
  double worst[3] = {0.0, 0.0, 0.0};
  for (double psi : psis) {
    const auto an = sensitivity::perturbation_matrices_sensitivity(*s.pm, s.bms, s.dbase, psi);
    const auto base = s.pm->at(psi);
    // The value part is the tangent of PerturbationModel::at.
    EXPECT_LT((an.value.M - base.M).cwiseAbs().maxCoeff(), 1e-12 * base.M.cwiseAbs().maxCoeff());
    EXPECT_LT((an.value.C - base.C).cwiseAbs().maxCoeff(), 1e-12 * base.C.cwiseAbs().maxCoeff());
    EXPECT_LT((an.value.K - base.K).cwiseAbs().maxCoeff(), 1e-12 * base.K.cwiseAbs().maxCoeff());
    const int nv = static_cast<int>(s.variables.size());
    std::vector<std::array<Eigen::MatrixXd, 3>> num(nv), ana(nv);
    double scale[3] = {0.0, 0.0, 0.0};
    for (int v = 0; v < nv; ++v) {
      stability::PerturbationMatrices P[4];
      for (int i = 0; i < 4; ++i) {
        P[i] = s.pert[v][i].pm->at(psi);
        Eigen::VectorXd S(n);
        for (int a = 0; a < n; ++a) S[a] = s.pert[v][i].sign[R[a]];
        P[i].M = S.asDiagonal() * P[i].M * S.asDiagonal();
        P[i].C = S.asDiagonal() * P[i].C * S.asDiagonal();
        P[i].K = S.asDiagonal() * P[i].K * S.asDiagonal();
      }
      const double h = s.step[v];
      num[v][0] = (P[0].M - 8.0 * P[1].M + 8.0 * P[2].M - P[3].M) / (12.0 * h);
      num[v][1] = (P[0].C - 8.0 * P[1].C + 8.0 * P[2].C - P[3].C) / (12.0 * h);
      num[v][2] = (P[0].K - 8.0 * P[1].K + 8.0 * P[2].K - P[3].K) / (12.0 * h);
      ana[v] = {an.d[v].M, an.d[v].C, an.d[v].K};
      for (int x = 0; x < 3; ++x) scale[x] = std::max(scale[x], num[v][x].cwiseAbs().maxCoeff());
    }
    const char* label[3] = {"dM", "dC", "dK"};
    for (int v = 0; v < nv; ++v)
      for (int x = 0; x < 3; ++x) {
        const double err = (ana[v][x] - num[v][x]).cwiseAbs().maxCoeff() / scale[x];
        worst[x] = std::max(worst[x], err);
        EXPECT_LT(err, tol) << label[x] << " " << names[s.variables[v]] << " psi " << psi << "\nanalytic\n"
                            << ana[v][x] << "\nfd\n"
                            << num[v][x];
      }
  }
  std::printf("  worst relative error: dM %.2e, dC %.2e, dK %.2e\n", worst[0], worst[1], worst[2]);
}

// (2) dα, dω of the roots 1L, 1F, 1T against central differences of floquet_stability.
void check_roots(const StabilityCase& s, double tol) {
  const auto names = section::design_names(s.sm);
  const auto t0 = std::chrono::steady_clock::now();
  const auto rs = sensitivity::floquet_root_sensitivity(*s.pm, s.floquet, s.bms, s.dbase);
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  const int nv = static_cast<int>(s.variables.size());
  ASSERT_EQ(rs.size(), s.floquet.roots.size());
  std::vector<stability::FloquetResult> fl(4 * nv);
  for (int v = 0; v < nv; ++v)
    for (int i = 0; i < 4; ++i)
      fl[4 * v + i] = stability::floquet_stability(*s.pert[v][i].pm, {kStabilityModes, kSteps});
  for (const char* label : kRoots) {
    int k = 0;
    while (k < static_cast<int>(rs.size()) && rs[k].label != label) ++k;
    ASSERT_LT(k, static_cast<int>(rs.size())) << label;
    Eigen::RowVectorXd fre(nv), fim(nv);
    for (int v = 0; v < nv; ++v) {
      double re[4], im[4];
      for (int i = 0; i < 4; ++i) {
        const auto* r = fl[4 * v + i].find(label);
        ASSERT_NE(r, nullptr);
        re[i] = r->real, im[i] = r->imag;
      }
      fre[v] = fd(re, s.step[v]), fim[v] = fd(im, s.step[v]);
    }
    {  // which branch ω = ±|arg λ|/2π + k the root takes (dω's sign in dλ)
      const auto* r = s.floquet.find(label);
      const double theta = std::abs(std::arg(r->multiplier)) / (2.0 * std::numbers::pi);
      std::printf("  %s: omega %.4f, |arg lambda|/2pi %.4f, Im lambda %+.2e\n", label, r->imag, theta,
                  r->multiplier.imag());
    }
    const double ere = (rs[k].dreal - fre).cwiseAbs().maxCoeff() / fre.cwiseAbs().maxCoeff();
    const double eim = (rs[k].dimag - fim).cwiseAbs().maxCoeff() / fim.cwiseAbs().maxCoeff();
    EXPECT_LT(ere, tol) << label << "\nanalytic " << rs[k].dreal << "\nfd       " << fre;
    EXPECT_LT(eim, tol) << label << "\nanalytic " << rs[k].dimag << "\nfd       " << fim;
    std::printf(
        "  %s: dalpha rel. error %.2e (max |dalpha| %.3e), domega rel. error %.2e (max |domega| %.3e)\n",
        label, ere, fre.cwiseAbs().maxCoeff(), eim, fim.cwiseAbs().maxCoeff());
  }
  std::printf("  floquet_root_sensitivity: %d variables, %.1f ms\n", nv, ms);
}

std::vector<int> element_variables(int element, std::initializer_list<int> which) {
  std::vector<int> out;
  for (int k : which) out.push_back(section::kDesignPerElement * element + k);
  return out;
}

}  // namespace

// Generic blade about its trimmed response: m_ns, y_ns, y0, EIy, EIz, GJ scales of two elements.
TEST(FloquetSensitivity, GenericBladeMatchesCentralDifferences) {
  const auto c = input::read_case(test::source_path("cases/generic.toml"));
  const auto a = pipeline::run(c, {true, false});
  std::vector<int> vars = element_variables(1, {0, 1, 2, 3, 4, 5});
  for (int j : element_variables(3, {0, 2, 5})) vars.push_back(j);
  const StabilityCase s = make_setup(c, vars, &*a.response, 1e-3);
  check_matrices(s, {0.4, 2.3, 5.1}, 1e-6);
  check_roots(s, 1e-6);
}

// Box-beam blade: b_s, h_s, t_b, t_h and the non-structural mass. The step is 5e-4: the 2L frequency's
// fourth-order difference has a truncation error of 1.2e-6 at 1e-3 and 2e-5 at 2e-3 (h⁴), 7e-8 here.
TEST(FloquetSensitivity, BoxBeamBladeMatchesCentralDifferences) {
  const auto c = input::read_case(test::source_path("cases/boxbeam.toml"));
  const auto a = pipeline::run(c, {true, false});
  std::vector<int> vars = element_variables(0, {2, 3, 4, 5});
  for (int j : element_variables(2, {0, 1, 4})) vars.push_back(j);
  const StabilityCase s = make_setup(c, vars, &*a.response, 5e-4);
  check_matrices(s, {1.0, 3.7}, 1e-6);
  check_roots(s, 1e-6);
}

// Articulated root with flap and lag springs and a lag damper, precone, pretwist, offsets, modal
// structural damping and Drees inflow, about an arbitrary base state: the terms the shipped cases
// leave at zero.
TEST(FloquetSensitivity, ArticulatedDampedBlade) {
  auto c = test::articulated_generic(false);
  c.analysis.structural_damping = 0.02;
  c.analysis.modes = 5;  // 1L 1F 1T 1A 2L: 2F and 2T are extra stability modes (no base state)
  c.aero->inflow = input::InflowModel::drees;
  std::vector<int> vars = element_variables(0, {0, 1, 3, 4, 5});
  for (int j : element_variables(4, {0, 2})) vars.push_back(j);
  const StabilityCase s = make_setup(c, vars, nullptr, 1e-3);
  ASSERT_TRUE(s.pm->model().articulated);
  EXPECT_EQ(s.pm->response_modes(), 5);
  EXPECT_EQ(s.pm->model().basis.modes, 7);
  EXPECT_GT(s.pm->model().structural_damping, 0.0);
  for (int v = 0; v < static_cast<int>(vars.size()); ++v)  // the hinge rows move with the design
    EXPECT_GT(s.bms.basis[v].droot_dv.norm() * s.bms.basis[v].droot_dw.norm(), 0.0);
  check_matrices(s, {0.7, 3.9}, 1e-6);
  check_roots(s, 1e-6);
}

// The shared-exponential loop gives multiplier_derivative's dλ; sizes are checked.
TEST(FloquetSensitivity, MatchesMultiplierDerivativeAndChecksSizes) {
  const auto c = input::read_case(test::source_path("cases/boxbeam.toml"));
  const auto a = pipeline::run(c, {true, false});
  const StabilityCase s = make_setup(c, element_variables(1, {4}), &*a.response, 1e-3);
  const auto rs = sensitivity::floquet_root_sensitivity(*s.pm, s.floquet, s.bms, s.dbase);
  const auto& prop = s.floquet.propagation;
  const int ns = static_cast<int>(s.floquet.samples.size());
  ASSERT_EQ(ns, 24);
  std::vector<sensitivity::PerturbationMatricesSensitivity> smp;
  for (int i = 0; i < ns; ++i)
    smp.push_back(sensitivity::perturbation_matrices_sensitivity(*s.pm, s.bms, s.dbase,
                                                                 stability::sample_azimuth(ns, i)));
  const std::vector<std::array<Eigen::MatrixXd, 2>> dA =
      reference::sampled_state_matrix_derivatives(s.floquet, smp)[0];
  for (std::size_t k = 0; k < s.floquet.roots.size(); ++k) {
    const auto& r = s.floquet.roots[k];
    const auto sw = sensitivity::multiplier_sweep(prop, s.floquet.right.col(r.eigen_index),
                                                  s.floquet.left.col(r.eigen_index));
    const std::complex<double> dl = sensitivity::multiplier_derivative(prop, sw, dA);
    EXPECT_NEAR(rs[k].dreal[0], sensitivity::root_real_part_derivative(r.multiplier, dl),
                1e-12 * std::abs(dl) + 1e-15);
  }
  std::vector<sensitivity::BaseStateDerivative> none;
  EXPECT_THROW(sensitivity::floquet_root_sensitivity(*s.pm, s.floquet, s.bms, none), std::invalid_argument);
  auto bad = s.dbase;
  bad[0].dharmonics.resize(2, 3);
  EXPECT_THROW(sensitivity::floquet_root_sensitivity(*s.pm, s.floquet, s.bms, bad), std::invalid_argument);
  // No base-state change: an empty dharmonics is allowed.
  auto design_only = s.dbase;
  design_only[0].dharmonics.resize(0, 0);
  EXPECT_NO_THROW(sensitivity::floquet_root_sensitivity(*s.pm, s.floquet, s.bms, design_only));
}

namespace {

double rel_diff(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return (a - b).cwiseAbs().maxCoeff() / std::max(b.cwiseAbs().maxCoeff(), 1e-300);
}

// The optimized path (stability-coordinate Jet, batched directions) against the previous
// implementation: dM, dC, dK at a few ψ and the root sensitivities, to round-off.
void check_against_reference(const StabilityCase& s, const std::vector<double>& psis, double tol) {
  const int nv = static_cast<int>(s.variables.size());
  double worst = 0.0;
  for (double psi : psis) {
    const auto f = sensitivity::perturbation_matrices_sensitivity(*s.pm, s.bms, s.dbase, psi);
    const auto r = reference::perturbation_matrices_sensitivity_reference(*s.pm, s.bms, s.dbase, psi);
    ASSERT_EQ(f.d.size(), r.d.size());
    const double e[3] = {rel_diff(f.value.M, r.value.M), rel_diff(f.value.C, r.value.C),
                         rel_diff(f.value.K, r.value.K)};
    for (double x : e) EXPECT_LT(x, tol) << "value, psi " << psi;
    for (int v = 0; v < nv; ++v) {
      const double d[3] = {rel_diff(f.d[v].M, r.d[v].M), rel_diff(f.d[v].C, r.d[v].C),
                           rel_diff(f.d[v].K, r.d[v].K)};
      for (double x : d) {
        EXPECT_LT(x, tol) << "variable " << v << ", psi " << psi;
        worst = std::max(worst, x);
      }
    }
  }
  const auto t0 = std::chrono::steady_clock::now();
  const auto fr = sensitivity::floquet_root_sensitivity(*s.pm, s.floquet, s.bms, s.dbase);
  const auto t1 = std::chrono::steady_clock::now();
  const auto rr = reference::floquet_root_sensitivity_reference(*s.pm, s.floquet, s.bms, s.dbase);
  const auto t2 = std::chrono::steady_clock::now();
  ASSERT_EQ(fr.size(), rr.size());
  double worst_root = 0.0;
  for (std::size_t k = 0; k < fr.size(); ++k) {
    EXPECT_EQ(fr[k].label, rr[k].label);
    const double e[2] = {rel_diff(fr[k].dreal, rr[k].dreal), rel_diff(fr[k].dimag, rr[k].dimag)};
    for (double x : e) {
      EXPECT_LT(x, tol) << fr[k].label;
      worst_root = std::max(worst_root, x);
    }
  }
  using ms = std::chrono::duration<double, std::milli>;
  std::printf(
      "  optimized vs reference: dM, dC, dK %.2e, %zu roots %.2e; %d variables %.1f ms (reference %.1f ms)\n",
      worst, fr.size(), worst_root, nv, ms(t1 - t0).count(), ms(t2 - t1).count());
}

}  // namespace

// Box beam, 13 variables (a batch of 16, three unused), a 4-mode stability model (padded) and an
// 8-mode one.
TEST(FloquetSensitivity, OptimizedMatchesReferenceBoxBeam) {
  const auto c = input::read_case(test::source_path("cases/boxbeam.toml"));
  const auto a = pipeline::run(c, {true, false});
  std::vector<int> vars;
  for (int j = 0; j < 13; ++j) vars.push_back(j);
  check_against_reference(make_setup(c, vars, &*a.response, 1e-3, false), {0.3, 2.9, 5.6}, 1e-12);
  check_against_reference(make_setup(c, {1, 7, 20}, &*a.response, 1e-3, false, 4), {1.1, 4.4}, 1e-12);
  // Eight stability modes: one chunk of 24 stability coordinates.
  check_against_reference(make_setup(c, {3, 9}, &*a.response, 1e-3, false, 8), {0.6}, 1e-12);
}

// All 30 variables of the box beam (one batch of 30, the adjoint Fréchet derivatives).
TEST(FloquetSensitivity, OptimizedMatchesReferenceBoxBeamAllVariables) {
#if defined(ROTOROPT_SANITIZED)
  // The sanitizer looks for memory errors: OptimizedMatchesReferenceBoxBeam runs the same code.
  GTEST_SKIP() << "the code paths of OptimizedMatchesReferenceBoxBeam";
#endif
  const auto c = input::read_case(test::source_path("cases/boxbeam.toml"));
  const auto a = pipeline::run(c, {true, false});
  std::vector<int> vars;
  for (int j = 0; j < 30; ++j) vars.push_back(j);
  check_against_reference(make_setup(c, vars, &*a.response, 1e-3, false), {2.2}, 1e-12);
}

// The articulated, damped blade with extra stability modes beyond the response basis.
TEST(FloquetSensitivity, OptimizedMatchesReferenceArticulated) {
  auto c = test::articulated_generic(false);
  c.analysis.structural_damping = 0.02;
  c.analysis.modes = 5;
  c.aero->inflow = input::InflowModel::drees;
  std::vector<int> vars = element_variables(0, {0, 1, 3, 4, 5});
  for (int j : element_variables(4, {0, 2})) vars.push_back(j);
  check_against_reference(make_setup(c, vars, nullptr, 1e-3, false), {0.7, 3.9}, 1e-12);
}

namespace {

// A function of two inputs using every operation of the section loads and a few more.
template <class T>
T multi_dual_probe(const T& x, const T& y) {
  using std::abs;
  using std::atan2;
  using std::cos;
  using std::exp;
  using std::log;
  using std::pow;
  using std::sin;
  using std::sqrt;
  using std::tan;
  T z = sin(x) * cos(y) + tan(0.3 * x) - exp(0.2 * y) / (1.5 + x * x) + log(2.0 + y * y);
  z += sqrt(1.0 + x * x + y * y) * abs(x - y) + atan2(y, 2.0 + x) + pow(1.2 + x * x, 1.7);
  z -= 2.0 / (3.0 + y) - (x - 0.5) * (1.0 - y) / 2.0;
  z *= 1.0 + 0.1 * x;
  z /= 2.0 - 0.1 * y;
  return -z + 0.5 - (x < y ? x : y);
}

}  // namespace

// MultiDual<Jet<N>, K> (flat) and MultiDual<double, K> (generic) against Dual per direction.
TEST(FloquetSensitivity, MultiDualMatchesDualPerDirection) {
  using J = Jet<2>;
  constexpr int K = 3;
  const double x0 = 0.4, y0 = -0.7;
  const double dx[K] = {1.0, -0.3, 0.0}, dy[K] = {0.2, 0.8, 0.0};
  MultiDual<J, K> x(J(x0, 0)), y(J(y0, 1));
  MultiDual<double, K> xs(x0), ys(y0);
  for (int k = 0; k < K; ++k) {
    x.set_direction(k, J(dx[k], J::Vec(0.5 * dx[k], -dy[k])));
    y.set_direction(k, J(dy[k], J::Vec(dy[k], 0.25)));
    xs.set_direction(k, dx[k]);
    ys.set_direction(k, dy[k]);
  }
  const auto m = multi_dual_probe(x, y);
  const auto ms = multi_dual_probe(xs, ys);
  for (int k = 0; k < K; ++k) {
    const Dual<J> xd(J(x0, 0), x.direction(k)), yd(J(y0, 1), y.direction(k));
    const Dual<J> d = multi_dual_probe(xd, yd);
    EXPECT_NEAR(m.a.a, d.a.a, 1e-14);
    EXPECT_NEAR((m.a.v - d.a.v).cwiseAbs().maxCoeff(), 0.0, 1e-13);
    EXPECT_NEAR(m.direction(k).a, d.d.a, 1e-13) << k;
    EXPECT_NEAR((m.direction(k).v - d.d.v).cwiseAbs().maxCoeff(), 0.0, 1e-13) << k;
    const Dual<double> ds = multi_dual_probe(Dual<double>(x0, dx[k]), Dual<double>(y0, dy[k]));
    EXPECT_NEAR(ms.a, ds.a, 1e-14);
    EXPECT_NEAR(ms.direction(k), ds.d, 1e-13) << k;
  }
}
