// Reverse mode over a Jet (core/jet_tape.hpp): the sweep against central differences of a closed-form
// function, and the Floquet adjoint's reverse pass against the forward-over-forward pass it replaced
// (an independent evaluation of the same second derivatives, computed here) at spanwise points of the
// box beam (one chunk of coordinates) and of the generic blade with 9 stability modes (two chunks).
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "rotoropt/core/jet_tape.hpp"
#include "rotoropt/input/case_input.hpp"
#include "rotoropt/pipeline/analysis.hpp"
#include "rotoropt/response/periodic_response.hpp"
#include "rotoropt/sensitivity/floquet_core.hpp"
#include "test_support.hpp"

using namespace rotoropt;
namespace floquet = rotoropt::sensitivity::floquet;

namespace {

// Every elementary operation of the tape, in a function of two scalars.
template <class T>
T closed_form(const T& x, const T& y) {
  const T a = sin(x) * y / (1.0 + x * x) + sqrt(y) * atan2(y, x) - cos(y) / x;
  const T b = tan(0.3 * x) + exp(0.2 * y) * log(y) + pow(y, 1.5) - abs(x - 2.0 * y);
  return a * b + 3.0 / (y + 1.0) - (x - 1.0) + (2.0 - y) * 0.5;
}

// Φ = ⟨z̄_v, z.v⟩ + z̄_a z.a for inputs x, y with Jet parts xv, yv (forward mode only).
double weighted(double x, double y, const Jet<2>::Vec& xv, const Jet<2>::Vec& yv, double za,
                const Jet<2>::Vec& zv) {
  const Jet<2> z = closed_form(Jet<2>(x, xv), Jet<2>(y, yv));
  return za * z.a + zv.dot(z.v);
}

}  // namespace

TEST(JetTape, SweepMatchesCentralDifferencesOfTheJetFunction) {
  const double x = 0.7, y = 1.3, za = 0.4;
  Jet<2>::Vec xv(1.0, -0.5), yv(0.25, 2.0), zv(-1.1, 0.6);
  JetTape<2> tape;
  const JetTape<2>::Scope scope(tape);
  const TapedJet<2> X = TapedJet<2>::input(Jet<2>(x, xv)), Y = TapedJet<2>::input(Jet<2>(y, yv));
  const TapedJet<2> Z = closed_form(X, Y);
  EXPECT_NEAR(Z.x.a, closed_form(x, y), 1e-14);
  tape.reset_adjoints(1);
  tape.value_adjoint(Z.id, 0) = za;
  tape.jet_adjoint(Z.id, 0) = zv;
  tape.sweep();
  const double h = 1e-5;  // Φ is O(1) with curvature O(1): truncation ~1e-10, round-off ~1e-11
  const double dx = (weighted(x + h, y, xv, yv, za, zv) - weighted(x - h, y, xv, yv, za, zv)) / (2 * h);
  const double dy = (weighted(x, y + h, xv, yv, za, zv) - weighted(x, y - h, xv, yv, za, zv)) / (2 * h);
  EXPECT_NEAR(tape.value_adjoint(X.id, 0), dx, 1e-8 * (1 + std::abs(dx)));
  EXPECT_NEAR(tape.value_adjoint(Y.id, 0), dy, 1e-8 * (1 + std::abs(dy)));
  // The Jet parts' adjoints: Φ is linear in them, ∂Φ/∂x.v = (∂z/∂x) z̄_v.
  const Jet<2> g = closed_form(Jet<2>(x, 0), Jet<2>(y, 1));
  for (int k = 0; k < 2; ++k) {
    EXPECT_NEAR(tape.jet_adjoint(X.id, 0)[k], g.v[0] * zv[k], 1e-13);
    EXPECT_NEAR(tape.jet_adjoint(Y.id, 0)[k], g.v[1] * zv[k], 1e-13);
  }
}

namespace {

void check_reverse_pass(input::CaseInput c, int stability_modes, int expected_chunks) {
  c.analysis.stability_modes = stability_modes;
  const pipeline::Analysis a = pipeline::run(c, {true, false, true});
  const stability::PerturbationModel pm(*a.blade, a.mesh, a.structure.modes, *a.response, stability_modes);
  const response::BladeModel& model = pm.model();
  const int n = pm.size(), m = model.basis.modes, mr = pm.response_modes();
  const floquet::ChunkPlan plan = floquet::chunk_plan(3 * n);
  ASSERT_EQ(static_cast<int>(plan.chunks.size()), expected_chunks);
  const std::vector<double> T_outer = response::outer_tension(model);
  Eigen::VectorXd p, pd, pdd, P = Eigen::VectorXd::Zero(m), Pd = P, Pdd = P;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const int nf = 3;
  std::vector<Eigen::MatrixXd> U(nf);
  std::vector<double> cw(nf);
  double worst = 0.0;
  for (double psi : {0.4, 3.9}) {
    response::harmonic_state(pm.harmonics(), psi, p, pd, pdd);
    P.head(mr) = p, Pd.head(mr) = pd, Pdd.head(mr) = pdd;
    for (std::size_t q : {std::size_t(0), model.basis.points.size() / 2, model.basis.points.size() - 1}) {
      floquet::StabilityPoint sp;
      floquet::make_stability_point(model, T_outer, pm.rows(), q, P, Pd, Pdd, sp);
      const floquet::PassInput in{&model, &sp, &pm.controls(), psi, nullptr};
      for (int f = 0; f < nf; ++f) {
        U[f] = Eigen::MatrixXd::NullaryExpr(floquet::kOut, 3 * n, [&] { return u(rng); });
        cw[f] = u(rng);
      }
      floquet::TangentSecondOrder so;
      floquet::tangent_second_order(plan, in, so);
      floquet::TangentReverse rev;
      floquet::tangent_reverse(plan, in, U, cw, rev);
      EXPECT_LT((rev.Jg - so.Jg).cwiseAbs().maxCoeff(), 1e-13 * (1 + so.Jg.cwiseAbs().maxCoeff()));
      EXPECT_LT((rev.JN - so.JN).cwiseAbs().maxCoeff(), 1e-13 * (1 + so.JN.cwiseAbs().maxCoeff()));
      EXPECT_NEAR(rev.N, so.N, 1e-13 * (1 + std::abs(so.N)));
      for (int f = 0; f < nf; ++f) {
        Eigen::Matrix<double, 1, floquet::kIn> xb = cw[f] * so.dN;
        for (int k = 0; k < floquet::kOut; ++k) xb += U[f].row(k) * so.H[k];
        const Eigen::MatrixXd Sb = so.Jx.transpose() * U[f];
        const double ex = (rev.xb[f] - xb).cwiseAbs().maxCoeff() / (1 + xb.cwiseAbs().maxCoeff());
        const double es = (rev.Sb[f] - Sb).cwiseAbs().maxCoeff() / (1 + Sb.cwiseAbs().maxCoeff());
        worst = std::max({worst, ex, es});
      }
    }
  }
  std::printf("reverse against forward over forward: worst relative difference %.2e\n", worst);
  EXPECT_LT(worst, 1e-11);
}

}  // namespace

TEST(JetTape, FloquetReversePassMatchesForwardOverForwardBoxBeam) {
  check_reverse_pass(input::read_case(test::source_path("cases/boxbeam.toml")), 6, 1);
}

TEST(JetTape, FloquetReversePassMatchesForwardOverForwardTwoChunks) {
  check_reverse_pass(input::read_case(test::source_path("cases/generic.toml")), 9, 2);
}

// A recorded number used after its tape's scope ended is a bug: a ContractError, not a crash.
TEST(JetTape, NumberOutsideItsScopeIsAContractError) {
  TapedJet<2> x;
  {
    JetTape<2> tape;
    const JetTape<2>::Scope scope(tape);
    x = TapedJet<2>::input(Jet<2>(1.5, 0));
  }
  EXPECT_THROW((void)(x * 2.0), ContractError);
  EXPECT_THROW((void)TapedJet<2>::input(Jet<2>(1.0)), ContractError);
  const TapedJet<2> c(3.0);  // a constant needs no tape
  EXPECT_EQ(value_of(c * 2.0), 6.0);
}
