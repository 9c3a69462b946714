// The explicit design derivative of the modal residual and the root loads (the right-hand side of
// Eq. 8) against central differences of evaluate_blade with the whole blade model rebuilt at D ± h:
// sections → structure → modes → make_blade_model, states and controls held fixed.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <stdexcept>

#include "rotoropt/input/case_input.hpp"
#include "rotoropt/pipeline/analysis.hpp"
#include "rotoropt/response/modal_residual.hpp"
#include "rotoropt/section/design.hpp"
#include "rotoropt/sensitivity/residual_sensitivity.hpp"
#include "test_support.hpp"

using namespace rotoropt;

namespace {

struct Built {
  structure::StructureResult st;
  response::BladeModel model;
};

Built build(const input::CaseInput& c, const structure::BladeMesh& mesh, const section::SectionModel& sm,
            const Eigen::VectorXd& D) {
  const auto sec = section::element_sections<double>(sm, D);
  Built b;
  b.st = structure::analyze_structure(mesh, sec);
  b.model = response::make_blade_model(c, mesh, b.st, sec, c.analysis.modes);
  return b;
}

struct State {
  Eigen::VectorXd p, pd, pdd;
  Eigen::Matrix<double, 5, 1> ctl;
  double psi = 0.0;
};

struct Worst {
  double r = 0.0, root = 0.0, tip = 0.0;
};

// Every entry of ∂r/∂D_j, ∂root/∂D_j (all variables) at every state against the fourth-order central
// stencil; errors relative to the largest entry of that function over all variables. Step 3e-4 of the
// variable's scale: the eigen-solution's noise (~1e-10 in ω², docs/model.md) bounds it below, and the
// generic y0 at 0 (c.g. on the elastic axis: weakly coupled shapes with large higher derivatives)
// above; its truncation error reaches 1e-6 of the largest entry at 1e-3 and 3e-5 at 3e-3.
Worst check(const input::CaseInput& c, const Eigen::VectorXd& D, const std::vector<State>& states,
            double tol) {
  const auto mesh = structure::make_blade_mesh(c);
  const auto sm = section::make_section_model(c);
  const Built base = build(c, mesh, sm, D);
  const int nd = static_cast<int>(D.size()), m = base.model.basis.modes;
  const auto sens = sensitivity::blade_model_sensitivity(mesh, sm, D, base.st, base.model);
  const auto names = section::design_names(sm);
  const Eigen::MatrixXd phi = response::basis_shapes(base.st.modes, base.model.basis);
  const Eigen::MatrixXd& M = base.st.matrices.M;
  // Perturbed models with their shapes' signs aligned to the baseline (S = diag ±1): with S flipping
  // the columns of Φ, evaluate_blade at (S p, S ṗ, S p̈) then S r is the aligned residual.
  struct Perturbed {
    Built b;
    Eigen::VectorXd sign;
  };
  std::vector<std::array<Perturbed, 4>> pert(nd);
  std::vector<double> step(nd);
  for (int j = 0; j < nd; ++j) {
    step[j] = 3e-4 * std::max(std::abs(D[j]), 1.0);
    const double k[4] = {-2.0, -1.0, 1.0, 2.0};
    for (int i = 0; i < 4; ++i) {
      Eigen::VectorXd Dk = D;
      Dk[j] += k[i] * step[j];
      Perturbed& P = pert[j][i];
      P.b = build(c, mesh, sm, Dk);
      EXPECT_EQ(P.b.model.basis.index, base.model.basis.index) << names[j];
      EXPECT_EQ(P.b.model.basis.labels, base.model.basis.labels) << names[j];
      const Eigen::MatrixXd phik = response::basis_shapes(P.b.st.modes, P.b.model.basis);
      P.sign.resize(m);
      for (int a = 0; a < m; ++a) P.sign[a] = phik.col(a).dot(M * phi.col(a)) < 0.0 ? -1.0 : 1.0;
    }
  }
  Worst worst;
  for (const State& s : states) {
    const auto rs = sensitivity::residual_sensitivity(base.model, sens, s.p, s.pd, s.pdd, s.ctl, s.psi);
    Eigen::MatrixXd fr(m, nd), froot(6, nd);
    for (int j = 0; j < nd; ++j) {
      Eigen::VectorXd r[4];
      response::Vector6 root[4];
      for (int i = 0; i < 4; ++i) {
        const Perturbed& P = pert[j][i];
        const Eigen::VectorXd S = P.sign;
        const auto ev = response::evaluate_blade(P.b.model, S.cwiseProduct(s.p), S.cwiseProduct(s.pd),
                                                 S.cwiseProduct(s.pdd), s.ctl, s.psi, false);
        r[i] = S.cwiseProduct(ev.r);
        root[i] = ev.root;
      }
      const double h = step[j];
      fr.col(j) = (r[0] - 8.0 * r[1] + 8.0 * r[2] - r[3]) / (12.0 * h);
      froot.col(j) = (root[0] - 8.0 * root[1] + 8.0 * root[2] - root[3]) / (12.0 * h);
    }
    const double er = (rs.dr - fr).cwiseAbs().maxCoeff() / fr.cwiseAbs().maxCoeff();
    const double eroot = (rs.droot - froot).cwiseAbs().maxCoeff() / froot.cwiseAbs().maxCoeff();
    worst.r = std::max(worst.r, er);
    worst.root = std::max(worst.root, eroot);
    for (int j = 0; j < nd; ++j) {
      EXPECT_LT((rs.dr.col(j) - fr.col(j)).cwiseAbs().maxCoeff(), tol * fr.cwiseAbs().maxCoeff())
          << names[j] << " psi " << s.psi << "\nanalytic " << rs.dr.col(j).transpose() << "\nfd       "
          << fr.col(j).transpose();
      EXPECT_LT((rs.droot.col(j) - froot.col(j)).cwiseAbs().maxCoeff(), tol * froot.cwiseAbs().maxCoeff())
          << names[j] << " psi " << s.psi << "\nanalytic " << rs.droot.col(j).transpose() << "\nfd       "
          << froot.col(j).transpose();
    }
  }
  // Tip rows (wind-tunnel trim's flapping equations), sign-aligned like the shapes.
  const Eigen::MatrixXd dtip = sensitivity::tip_w_sensitivity(sens);
  Eigen::MatrixXd ftip(m, nd);
  for (int j = 0; j < nd; ++j) {
    Eigen::VectorXd t[4];
    for (int i = 0; i < 4; ++i)
      t[i] = pert[j][i].sign.cwiseProduct(pert[j][i].b.model.basis.tip_w.transpose());
    ftip.col(j) = (t[0] - 8.0 * t[1] + 8.0 * t[2] - t[3]) / (12.0 * step[j]);
  }
  worst.tip = (dtip - ftip).cwiseAbs().maxCoeff() / ftip.cwiseAbs().maxCoeff();
  EXPECT_LT(worst.tip, tol);
  std::printf("  worst relative error: dr %.2e, droot %.2e, dtip_w %.2e\n", worst.r, worst.root, worst.tip);
  return worst;
}

// An arbitrary deflected, moving state with nonzero controls.
State arbitrary_state(int m, double psi) {
  State s;
  s.p.resize(m), s.pd.resize(m), s.pdd.resize(m);
  for (int k = 0; k < m; ++k)
    s.p[k] = 0.01 * std::sin(1.0 + k), s.pd[k] = 0.02 * std::cos(2.0 + k),
    s.pdd[k] = 0.01 * std::sin(3.0 * k);
  s.ctl << 0.14, 0.02, -0.07, 0.05, 0.06;
  s.psi = psi;
  return s;
}

// Converged trimmed states at a few azimuths, plus an arbitrary one.
std::vector<State> trimmed_states(const input::CaseInput& c) {
  const auto a = pipeline::run(c, {true, false, false});
  std::vector<State> out;
  for (double psi : {0.3, 2.0, 4.4}) {
    State s;
    a.response->state_at(psi, s.p, s.pd, s.pdd);
    s.ctl = a.response->trim.controls();
    s.psi = psi;
    out.push_back(s);
  }
  out.push_back(arbitrary_state(a.blade->basis.modes, 1.1));
  return out;
}

void check_shipped(const char* file) {
  const auto c = input::read_case(test::source_path(std::string("cases/") + file));
  check(c, section::initial_design(c), trimmed_states(c), 1e-6);
}

}  // namespace

TEST(ResidualSensitivity, GenericBladeMatchesCentralDifferences) {
  check_shipped("generic.toml");
}

TEST(ResidualSensitivity, BoxBeamBladeMatchesCentralDifferences) {
  check_shipped("boxbeam.toml");
}

// Articulated root with flap and lag springs and a lag damper, precone, pretwist, a c.g. and tension
// axis offset, and modal structural damping: the terms the shipped cases leave at zero.
TEST(ResidualSensitivity, ArticulatedPreconedTwistedDampedBlade) {
  auto c = test::articulated_generic(false);
  c.analysis.structural_damping = 0.02;
  c.analysis.modes = 8;
  c.aero->inflow = input::InflowModel::drees;
  const Eigen::VectorXd D = section::initial_design(c);
  check(c, D, {arbitrary_state(8, 0.7), arbitrary_state(8, 3.9)}, 1e-6);
}

// A chosen subset of variables gives the same columns as all of them; an index out of range and a
// design of the wrong size are errors.
TEST(ResidualSensitivity, SubsetOfVariablesAndContracts) {
  const auto c = input::read_case(test::source_path("cases/boxbeam.toml"));
  const auto mesh = structure::make_blade_mesh(c);
  const auto sm = section::make_section_model(c);
  const Eigen::VectorXd D = section::initial_design(c);
  const Built b = build(c, mesh, sm, D);
  const State s = arbitrary_state(b.model.basis.modes, 2.5);
  const auto all = sensitivity::residual_sensitivity(
      b.model, sensitivity::blade_model_sensitivity(mesh, sm, D, b.st, b.model), s.p, s.pd, s.pdd, s.ctl,
      s.psi);
  const std::vector<int> subset = {29, 3, 14, 0};
  const auto sub = sensitivity::residual_sensitivity(
      b.model, sensitivity::blade_model_sensitivity(mesh, sm, D, b.st, b.model, subset), s.p, s.pd, s.pdd,
      s.ctl, s.psi);
  ASSERT_EQ(sub.dr.cols(), 4);
  for (int c2 = 0; c2 < 4; ++c2) {
    EXPECT_LT((sub.dr.col(c2) - all.dr.col(subset[c2])).cwiseAbs().maxCoeff(),
              1e-12 * all.dr.cwiseAbs().maxCoeff());
    EXPECT_LT((sub.droot.col(c2) - all.droot.col(subset[c2])).cwiseAbs().maxCoeff(),
              1e-12 * all.droot.cwiseAbs().maxCoeff());
  }
  EXPECT_THROW(sensitivity::blade_model_sensitivity(mesh, sm, D, b.st, b.model, {30}), std::invalid_argument);
  EXPECT_THROW(sensitivity::blade_model_sensitivity(mesh, sm, D, b.st, b.model, {-1}), std::invalid_argument);
  EXPECT_THROW(sensitivity::blade_model_sensitivity(mesh, sm, Eigen::VectorXd(D.head(12)), b.st, b.model),
               std::invalid_argument);
}

// The total root-load derivative of the force summation (one Jet pass with the controls) equals the
// explicit design derivative plus the exact state and control Jacobians of evaluate_blade times the
// given directions; an articulated, preconed, twisted, damped blade so that every term is present.
TEST(ResidualSensitivity, RootLoadTotalDerivativeMatchesItsParts) {
  auto c = input::read_case(test::source_path("cases/generic.toml"));
  c.rotor.root = input::RootType::articulated;
  c.rotor.hub_offset = 0.05;
  c.rotor.flap_spring = 0.05;
  c.rotor.lag_damper = 0.02;
  c.rotor.precone_deg = 2.5;
  c.blade.properties.eg.values = {0.002};
  c.analysis.modes = 8;
  const auto mesh = structure::make_blade_mesh(c);
  const auto sm = section::make_section_model(c);
  const Eigen::VectorXd D = section::initial_design(c);
  const Built b = build(c, mesh, sm, D);
  const auto bs = sensitivity::blade_model_sensitivity(mesh, sm, D, b.st, b.model);
  const int m = b.model.basis.modes, nv = static_cast<int>(bs.variables.size());
  const State s = arbitrary_state(m, 1.3);
  const Eigen::MatrixXd dP = Eigen::MatrixXd::Random(m, nv), dPd = Eigen::MatrixXd::Random(m, nv),
                        dPdd = Eigen::MatrixXd::Random(m, nv), dc = Eigen::MatrixXd::Random(5, nv);
  const Eigen::MatrixXd total =
      sensitivity::root_load_derivative(b.model, bs, s.p, s.pd, s.pdd, dP, dPd, dPdd, s.ctl, dc, s.psi);
  const auto rs = sensitivity::residual_sensitivity(b.model, bs, s.p, s.pd, s.pdd, s.ctl, s.psi);
  const auto ev = response::evaluate_blade(b.model, s.p, s.pd, s.pdd, s.ctl, s.psi, true);
  const Eigen::MatrixXd parts =
      rs.droot + ev.jac->root_p * dP + ev.jac->root_v * dPd + ev.jac->root_a * dPdd + ev.jac->root_c * dc;
  EXPECT_LT((total - parts).cwiseAbs().maxCoeff(), 1e-12 * parts.cwiseAbs().maxCoeff());
  EXPECT_THROW(sensitivity::root_load_derivative(b.model, bs, s.p, s.pd, s.pdd, dP.leftCols(3), dPd, dPdd,
                                                 s.ctl, dc, s.psi),
               std::invalid_argument);
}
