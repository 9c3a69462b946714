// Adjoint of the modal basis and of the structure stage against the direct method (itself verified
// against finite differences in test_structure_sensitivity.cpp and test_residual_sensitivity.cpp):
// the identity ⟨adjoint, direction⟩ = ⟨seed, direct derivative⟩ on random seeds.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "gradient_checker.hpp"
#include "rotoropt/input/case_input.hpp"
#include "rotoropt/response/modal_residual.hpp"
#include "rotoropt/section/design.hpp"
#include "rotoropt/sensitivity/model_adjoint.hpp"
#include "rotoropt/sensitivity/residual_sensitivity.hpp"
#include "rotoropt/sensitivity/structure_adjoint.hpp"
#include "rotoropt/sensitivity/structure_sensitivity.hpp"
#include "rotoropt/structure/blade_structure.hpp"
#include "rotoropt/structure/modes.hpp"
#include "test_support.hpp"

using namespace rotoropt;

namespace {

constexpr int kSec = section::SectionProperties<double>::size;

struct Blade {
  input::CaseInput c;
  structure::BladeMesh mesh;
  section::SectionModel sm;
  Eigen::VectorXd D;
  double Ib = 0.0;
  structure::StructureResult st;
  response::BladeModel model;
};

Blade make_setup(const input::CaseInput& c) {
  Blade s;
  s.c = c;
  s.mesh = structure::make_blade_mesh(c);
  s.sm = section::make_section_model(c);
  s.D = section::initial_design(c);
  s.Ib = structure::autorotation_inertia<double>(
      s.mesh, section::element_sections<double>(s.sm, section::baseline_design(c)));
  const auto sec = section::element_sections<double>(s.sm, s.D);
  s.st = structure::analyze_structure(s.mesh, sec);
  s.model = response::make_blade_model(c, s.mesh, s.st, sec, c.analysis.modes);
  return s;
}

Blade case_file(const char* file) {
  return make_setup(input::read_case(test::source_path(std::string("cases/") + file)));
}

// The articulated root of test_direct_sensitivity.cpp: springs, damper, hub offset, precone, twist, offsets.
Blade articulated() {
  auto c = test::articulated_generic();
  c.analysis.modes = 8;
  return make_setup(c);
}

Eigen::MatrixXd random_matrix(std::mt19937& rng, int r, int c) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::MatrixXd m(r, c);
  for (int j = 0; j < c; ++j)
    for (int i = 0; i < r; ++i) m(i, j) = u(rng);
  return m;
}

sensitivity::BladeModelAdjoint random_adjoint(std::mt19937& rng, const response::BladeModel& model) {
  sensitivity::BladeModelAdjoint a = sensitivity::zero_model_adjoint(model);
  for (auto& s : a.sections) {
    const Eigen::MatrixXd r = random_matrix(rng, kSec, 1);
    for (int i = 0; i < kSec; ++i) s[i] = r(i, 0);
  }
  for (auto& B : a.B) B = random_matrix(rng, response::kSlots, static_cast<int>(B.cols()));
  for (auto& G : a.G) G = random_matrix(rng, static_cast<int>(G.rows()), static_cast<int>(G.cols()));
  const int m = model.basis.modes;
  a.root_dw = random_matrix(rng, 1, m), a.root_dv = random_matrix(rng, 1, m);
  a.tip_w = random_matrix(rng, 1, m), a.tip_v = random_matrix(rng, 1, m),
  a.tip_phi = random_matrix(rng, 1, m);
  a.omega = random_matrix(rng, m, 1);
  return a;
}

double inner(const sensitivity::BladeModelAdjoint& a, const response::ModalBasisDerivative& d) {
  double sum = 0.0;
  for (std::size_t q = 0; q < a.B.size(); ++q) sum += a.B[q].cwiseProduct(d.dB[q]).sum();
  for (std::size_t q = 0; q < a.G.size(); ++q) sum += a.G[q].cwiseProduct(d.dG[q]).sum();
  return sum + a.root_dw.dot(d.droot_dw) + a.root_dv.dot(d.droot_dv) + a.tip_w.dot(d.dtip_w) +
         a.tip_v.dot(d.dtip_v) + a.tip_phi.dot(d.dtip_phi);
}

// Worst |x − ref| relative to the largest |ref| of the row, over all rows.
double worst_row_error(const Eigen::MatrixXd& x, const Eigen::MatrixXd& ref) {
  double worst = 0.0;
  for (int r = 0; r < ref.rows(); ++r)
    worst = std::max(worst, (x.row(r) - ref.row(r)).cwiseAbs().maxCoeff() / ref.row(r).cwiseAbs().maxCoeff());
  return worst;
}

// Random seeds from random BladeModelAdjoints (plus ∂f/∂ω of modes outside the basis and ∂f/∂(I/I_b))
// against Σ contract(a, direct, c) + ω̄·dfrequency + Ā·dautorotation_ratio for every variable.
double check_random_seeds(const Blade& s, int seeds) {
  std::mt19937 rng(7);
  const auto direct = sensitivity::blade_model_sensitivity(s.mesh, s.sm, s.D, s.st, s.model);
  const int nm = static_cast<int>(s.st.modes.omega2.size());
  const auto ss = sensitivity::structure_sensitivity(s.mesh, s.sm, s.D, s.st, s.Ib, {});
  std::vector<sensitivity::StructureAdjointSeed> in;
  Eigen::MatrixXd ref(seeds, s.D.size());
  for (int t = 0; t < seeds; ++t) {
    const auto a = random_adjoint(rng, s.model);
    auto seed = sensitivity::structure_seed(s.mesh, s.st, s.model, a);
    // Two further frequencies (not in the basis), with their own bars.
    std::vector<int> extra;
    for (int k = 0; k < nm && extra.size() < 2; ++k)
      if (std::find(seed.modes.begin(), seed.modes.end(), k) == seed.modes.end()) extra.push_back(k);
    const Eigen::MatrixXd wextra = random_matrix(rng, static_cast<int>(extra.size()), 1);
    const int m0 = static_cast<int>(seed.modes.size());
    seed.modes.insert(seed.modes.end(), extra.begin(), extra.end());
    seed.dshapes.conservativeResize(Eigen::NoChange, seed.modes.size());
    seed.dshapes.rightCols(extra.size()).setZero();
    seed.domega.conservativeResize(seed.modes.size());
    seed.domega.tail(extra.size()) = wextra.col(0);
    seed.dautorotation = random_matrix(rng, 1, 1)(0, 0);
    for (int j = 0; j < s.D.size(); ++j) {
      double r = sensitivity::contract(a, direct, j) + seed.dautorotation * ss.dautorotation_ratio[j];
      for (std::size_t k = 0; k < extra.size(); ++k) r += wextra(k, 0) * ss.dfrequency(extra[k], j);
      ref(t, j) = r;
    }
    EXPECT_EQ(m0, s.model.basis.modes);
    in.push_back(std::move(seed));
  }
  const Eigen::MatrixXd g = sensitivity::structure_adjoint_gradient(s.mesh, s.sm, s.D, s.st, s.Ib, in);
  EXPECT_EQ(g.rows(), seeds);
  EXPECT_EQ(g.cols(), s.D.size());
  return worst_row_error(g, ref);
}

}  // namespace

// ⟨W, dΦ⟩ = Σ_q ⟨B̄_q, dB_q⟩ + ⟨Ḡ_q, dG_q⟩ + rows, with dB, dG from modal_basis_derivative.
TEST(ModalBasisAdjoint, TransposeOfTheBasisDerivative) {
  const Blade s = case_file("generic.toml");
  const Eigen::MatrixXd phi = response::basis_shapes(s.st.modes, s.model.basis);
  std::mt19937 rng(3);
  double worst = 0.0;
  for (int trial = 0; trial < 3; ++trial) {
    const auto a = random_adjoint(rng, s.model);
    const Eigen::MatrixXd W = response::modal_basis_adjoint(s.mesh, phi, a.B, a.G, a.root_dw, a.root_dv,
                                                            a.tip_w, a.tip_v, a.tip_phi);
    ASSERT_EQ(W.rows(), phi.rows());
    ASSERT_EQ(W.cols(), phi.cols());
    for (int k = 0; k < 3; ++k) {
      const Eigen::MatrixXd dphi =
          random_matrix(rng, static_cast<int>(phi.rows()), static_cast<int>(phi.cols()));
      const auto d = response::modal_basis_derivative(s.mesh, phi, dphi, Eigen::VectorXd());
      const double ref = inner(a, d), got = W.cwiseProduct(dphi).sum();
      worst = std::max(worst, std::abs(got - ref) / std::abs(ref));
    }
  }
  std::printf("worst relative error %.2e\n", worst);
  EXPECT_LT(worst, 1e-12);
  // Empty bars are zero.
  const Eigen::MatrixXd Z = response::modal_basis_adjoint(s.mesh, phi, {}, {}, {}, {}, {}, {}, {});
  EXPECT_EQ(Z.cwiseAbs().maxCoeff(), 0.0);
}

TEST(StructureAdjoint, GenericBladeRandomSeedsMatchDirect) {
  const double worst = check_random_seeds(case_file("generic.toml"), 3);
  std::printf("worst relative error %.2e\n", worst);
  EXPECT_LT(worst, 1e-10);
}

TEST(StructureAdjoint, BoxBeamBladeRandomSeedsMatchDirect) {
  const double worst = check_random_seeds(case_file("boxbeam.toml"), 3);
  std::printf("worst relative error %.2e\n", worst);
  EXPECT_LT(worst, 1e-10);
}

TEST(StructureAdjoint, ArticulatedRootRandomSeedsMatchDirect) {
  const double worst = check_random_seeds(articulated(), 2);
  std::printf("worst relative error %.2e\n", worst);
  EXPECT_LT(worst, 1e-10);
}

// ω_i alone (ω̄ = e_i) is the direct method's dfrequency row, for the first ten modes.
TEST(StructureAdjoint, FrequencyFunctionsMatchDirect) {
  const Blade s = case_file("boxbeam.toml");
  const auto ss = sensitivity::structure_sensitivity(s.mesh, s.sm, s.D, s.st, s.Ib, {});
  std::vector<sensitivity::StructureAdjointSeed> seeds(10);
  for (int i = 0; i < 10; ++i) {
    seeds[i].modes = {i};
    seeds[i].domega = Eigen::VectorXd::Ones(1);
  }
  const Eigen::MatrixXd g = sensitivity::structure_adjoint_gradient(s.mesh, s.sm, s.D, s.st, s.Ib, seeds);
  const double worst = worst_row_error(g, ss.dfrequency.topRows(10));
  std::printf("worst relative error %.2e\n", worst);
  EXPECT_LT(worst, 1e-10);
}

// A subset of variables gives the same columns as all of them.
// The adjoint gradients of the first ten frequencies, of a weighted sum of a response mode's shape
// and of I/I_b against the step-choosing central differences of the structure analysis itself.
TEST(StructureAdjoint, FunctionsMatchCentralDifferences) {
  for (const char* file : {"generic.toml", "boxbeam.toml"}) {
    SCOPED_TRACE(file);
    const Blade s = case_file(file);
    std::vector<sensitivity::StructureAdjointSeed> seeds(12);
    for (int i = 0; i < 10; ++i) {
      seeds[i].modes = {i};
      seeds[i].domega = Eigen::VectorXd::Ones(1);
    }
    const int k = s.model.basis.index[1];  // a response mode
    std::mt19937 rng(3);
    const Eigen::MatrixXd weights = random_matrix(rng, static_cast<int>(s.st.modes.shapes.rows()), 1);
    seeds[10].modes = {k};
    seeds[10].dshapes = weights;
    seeds[11].dautorotation = 1.0;
    const Eigen::MatrixXd g = sensitivity::structure_adjoint_gradient(s.mesh, s.sm, s.D, s.st, s.Ib, seeds);
    const Eigen::MatrixXd& M = s.st.matrices.M;
    const Eigen::VectorXd phi = s.st.modes.shapes.col(k);
    const auto f = [&](const Eigen::VectorXd& y) {
      const auto st = structure::analyze_structure(s.mesh, section::element_sections<double>(s.sm, y));
      Eigen::VectorXd v(12);
      v.head(10) = st.modes.omega2.head(10).cwiseSqrt();
      const Eigen::VectorXd w = st.modes.shapes.col(k);
      v[10] = weights.col(0).dot(w.dot(M * phi) < 0 ? -w : w);  // the sign aligned with the base shape
      v[11] = st.autorotation_inertia / s.Ib;
      return v;
    };
    sensitivity::GradientCheckOptions options;
    options.tolerance = 1e-5;
    options.variable_names = section::design_names(s.sm);
    EXPECT_GRADIENT_MATCHES_WITH(f, s.D, test::unit_or_magnitude(s.D), g, options);
  }
}

TEST(StructureAdjoint, SubsetOfVariables) {
  const Blade s = case_file("generic.toml");
  std::mt19937 rng(11);
  std::vector<sensitivity::StructureAdjointSeed> seeds;
  for (int t = 0; t < 2; ++t)
    seeds.push_back(sensitivity::structure_seed(s.mesh, s.st, s.model, random_adjoint(rng, s.model)));
  const Eigen::MatrixXd all = sensitivity::structure_adjoint_gradient(s.mesh, s.sm, s.D, s.st, s.Ib, seeds);
  const std::vector<int> subset = {29, 3, 17, 4};
  const Eigen::MatrixXd sub =
      sensitivity::structure_adjoint_gradient(s.mesh, s.sm, s.D, s.st, s.Ib, seeds, subset);
  ASSERT_EQ(sub.cols(), 4);
  for (std::size_t c = 0; c < subset.size(); ++c)
    EXPECT_LT((sub.col(c) - all.col(subset[c])).cwiseAbs().maxCoeff(), 1e-14 * all.cwiseAbs().maxCoeff());
  EXPECT_THROW(sensitivity::structure_adjoint_gradient(s.mesh, s.sm, s.D, s.st, s.Ib, seeds, {30}),
               std::invalid_argument);
}

// A seeded mode with a repeated frequency has no unique shape derivative: named error, as the direct
// method. Bars of the wrong size are refused.
TEST(StructureAdjoint, RepeatedFrequencyAndSizesAreErrors) {
  Blade s = case_file("generic.toml");
  std::vector<sensitivity::StructureAdjointSeed> seeds(1);
  seeds[0].modes = {1};
  seeds[0].domega = Eigen::VectorXd::Ones(1);
  structure::StructureResult st = s.st;
  st.modes.omega2[2] = st.modes.omega2[1];
  EXPECT_THROW(sensitivity::structure_adjoint_gradient(s.mesh, s.sm, s.D, st, s.Ib, seeds),
               std::runtime_error);
  seeds[0].domega = Eigen::VectorXd::Ones(2);
  EXPECT_THROW(sensitivity::structure_adjoint_gradient(s.mesh, s.sm, s.D, s.st, s.Ib, seeds),
               std::invalid_argument);
  const Eigen::MatrixXd phi = response::basis_shapes(s.st.modes, s.model.basis);
  const Eigen::RowVectorXd short_row = Eigen::RowVectorXd::Ones(phi.cols() - 1);
  EXPECT_THROW(response::modal_basis_adjoint(s.mesh, phi, {}, {}, short_row, {}, {}, {}, {}),
               std::invalid_argument);
}
