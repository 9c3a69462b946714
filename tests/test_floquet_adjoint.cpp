// Adjoint sensitivities of the Floquet roots against the direct method: for every design variable c,
//   dα_c = contract(model_real, s, c) + ⟨harmonics_real, dH_c⟩ + controls_real · dc_c
// (and the same for ω) must equal floquet_root_sensitivity's column c (itself tested against
// central differences of the whole stability stage, test_floquet_sensitivity.cpp).
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "rotoropt/input/case_input.hpp"
#include "rotoropt/pipeline/analysis.hpp"
#include "rotoropt/response/modal_residual.hpp"
#include "rotoropt/section/design.hpp"
#include "rotoropt/sensitivity/floquet_adjoint.hpp"
#include "rotoropt/sensitivity/floquet_sensitivity.hpp"
#include "rotoropt/sensitivity/model_adjoint.hpp"
#include "rotoropt/sensitivity/residual_sensitivity.hpp"
#include "rotoropt/sensitivity/structure_sensitivity.hpp"
#include "rotoropt/stability/floquet.hpp"
#include "test_support.hpp"

using namespace rotoropt;

namespace {

constexpr int kStabilityModes = 6;
constexpr int kSteps = 64;

struct AdjointCase {
  std::unique_ptr<stability::PerturbationModel> pm;
  stability::FloquetResult floquet;
  sensitivity::BladeModelSensitivity bms;
  std::vector<sensitivity::BaseStateDerivative> dbase;
};

// Which parts of the base state move: harmonics, controls.
enum class Base { both, harmonics, controls, none };

// An arbitrary change of the harmonic content and controls for variable c, of the base state's size.
sensitivity::BaseStateDerivative direction(const Eigen::MatrixXd& H, int c, Base which) {
  sensitivity::BaseStateDerivative d;
  const double scale = std::max(H.cwiseAbs().maxCoeff(), 1e-3);
  if (which == Base::both || which == Base::harmonics) {
    d.dharmonics.resize(H.rows(), H.cols());
    for (int i = 0; i < H.rows(); ++i)
      for (int k = 0; k < H.cols(); ++k)
        d.dharmonics(i, k) = 0.3 * scale * std::sin(1.3 * i + 0.7 * k + 0.4 + c) / (1.0 + 0.5 * k);
  }
  if (which == Base::both || which == Base::controls) {
    d.dcontrols << 0.01, 0.005, -0.004, 0.002, 0.003;
    d.dcontrols *= 1.0 + 0.3 * std::cos(c);
  }
  return d;
}

// All design variables of the case; base state its trimmed response or, when null, an arbitrary one.
AdjointCase make_case(const input::CaseInput& c, const response::PeriodicResponse* response, Base which,
                      int stability_modes = kStabilityModes) {
  AdjointCase s;
  const auto mesh = structure::make_blade_mesh(c);
  const auto sm = section::make_section_model(c);
  const Eigen::VectorXd D = section::initial_design(c);
  const auto sec = section::element_sections<double>(sm, D);
  const auto st = structure::analyze_structure(mesh, sec);
  const auto model = response::make_blade_model(c, mesh, st, sec, c.analysis.modes);
  response::PeriodicResponse base;
  if (response) {
    base = *response;
  } else {
    const int m = model.basis.modes, nh = 7;
    base.harmonics.resize(m, nh);
    for (int i = 0; i < m; ++i)
      for (int k = 0; k < nh; ++k)
        base.harmonics(i, k) =
            0.02 * std::cos(0.9 * i + 1.7 * k) / (1.0 + k) / std::max(1.0, std::pow(model.basis.omega[i], 2));
    base.trim.theta0 = 0.15, base.trim.theta1c = 0.03, base.trim.theta1s = -0.06, base.trim.lambda = 0.05,
    base.trim.alpha_s = 0.04;
  }
  s.pm = std::make_unique<stability::PerturbationModel>(model, mesh, st.modes, base, stability_modes);
  s.floquet = stability::floquet_stability(*s.pm, {stability_modes, kSteps});
  const auto& index = s.pm->model().basis.index;
  const auto ss = sensitivity::structure_sensitivity(mesh, sm, D, st, 1.0, index);
  std::vector<int> vars;
  for (int j = 0; j < D.size(); ++j) vars.push_back(j);
  s.bms = sensitivity::blade_model_sensitivity(mesh, sm, D, st, ss, s.pm->model(), vars);
  for (std::size_t v = 0; v < vars.size(); ++v)
    s.dbase.push_back(direction(base.harmonics, static_cast<int>(v), which));
  return s;
}

double inner(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return b.size() == 0 ? 0.0 : a.cwiseProduct(b).sum();
}

// The defining identity for all roots and variables; returns the worst error relative to each row's
// largest entry. `pieces`: the largest share of the model, harmonic and control terms in a row.
double check_identity(const AdjointCase& s, double tol, std::array<double, 3>* pieces = nullptr) {
  const auto direct = sensitivity::floquet_root_sensitivity(*s.pm, s.floquet, s.bms, s.dbase);
  const std::vector<std::string> labels(s.pm->labels().begin(), s.pm->labels().end());
  const auto adj = sensitivity::floquet_root_adjoint(*s.pm, s.floquet, labels);
  EXPECT_EQ(adj.size(), labels.size());
  const int nv = static_cast<int>(s.dbase.size());
  double worst = 0.0;
  for (std::size_t k = 0; k < adj.size(); ++k) {
    EXPECT_EQ(adj[k].label, labels[k]);
    std::size_t d = 0;
    while (d < direct.size() && direct[d].label != labels[k]) ++d;
    EXPECT_LT(d, direct.size()) << labels[k];
    if (d == direct.size()) continue;
    EXPECT_EQ(adj[k].harmonics_real.rows(), s.pm->response_modes());
    EXPECT_EQ(adj[k].harmonics_real.cols(), s.pm->harmonics().cols());
    Eigen::RowVectorXd re(nv), im(nv);
    Eigen::Matrix<double, 3, Eigen::Dynamic> pre(3, nv), pim(3, nv);
    for (int c = 0; c < nv; ++c) {
      pre.col(c) << sensitivity::contract(adj[k].model_real, s.bms, c),
          inner(adj[k].harmonics_real, s.dbase[c].dharmonics), adj[k].controls_real.dot(s.dbase[c].dcontrols);
      pim.col(c) << sensitivity::contract(adj[k].model_imag, s.bms, c),
          inner(adj[k].harmonics_imag, s.dbase[c].dharmonics), adj[k].controls_imag.dot(s.dbase[c].dcontrols);
      re[c] = pre.col(c).sum(), im[c] = pim.col(c).sum();
    }
    if (pieces)
      for (int i = 0; i < 3; ++i)
        (*pieces)[i] =
            std::max({(*pieces)[i], pre.row(i).cwiseAbs().maxCoeff() / direct[d].dreal.cwiseAbs().maxCoeff(),
                      pim.row(i).cwiseAbs().maxCoeff() / direct[d].dimag.cwiseAbs().maxCoeff()});
    const double ere = (re - direct[d].dreal).cwiseAbs().maxCoeff() / direct[d].dreal.cwiseAbs().maxCoeff();
    const double eim = (im - direct[d].dimag).cwiseAbs().maxCoeff() / direct[d].dimag.cwiseAbs().maxCoeff();
    EXPECT_LT(ere, tol) << labels[k] << "\nadjoint " << re << "\ndirect  " << direct[d].dreal;
    EXPECT_LT(eim, tol) << labels[k] << "\nadjoint " << im << "\ndirect  " << direct[d].dimag;
    worst = std::max({worst, ere, eim});
  }
  std::printf("  adjoint vs direct, %zu roots, %d variables: worst relative error %.2e\n", adj.size(), nv,
              worst);
  return worst;
}

// The identity with every piece (design, harmonics, controls) contributing.
void check_pieces(const AdjointCase& s) {
  std::array<double, 3> pieces = {0.0, 0.0, 0.0};
  check_identity(s, 1e-9, &pieces);
  std::printf("  largest share: model %.2e, harmonics %.2e, controls %.2e\n", pieces[0], pieces[1],
              pieces[2]);
  for (double x : pieces) EXPECT_GT(x, 1e-3);
}

input::CaseInput articulated_case() {
  auto c = test::articulated_generic(false);
  c.analysis.structural_damping = 0.02;
  c.analysis.modes = 5;  // 2F and 2T are extra stability modes (no base state)
  c.aero->inflow = input::InflowModel::drees;
  return c;
}

// Under AddressSanitizer (memory errors, not numbers) the blades that share the code paths of others
// are left out: the generic blade (the box beam's paths) and the articulated pieces one at a time.
#if defined(ROTOROPT_SANITIZED)
constexpr bool kSanitized = true;
#else
constexpr bool kSanitized = false;
#endif

}  // namespace

TEST(FloquetAdjoint, GenericBladeMatchesDirect) {
  if (kSanitized) GTEST_SKIP() << "the box beam's code paths (BoxBeamBladeMatchesDirect)";
  const auto c = input::read_case(test::source_path("cases/generic.toml"));
  const auto a = pipeline::run(c, {true, false});
  check_pieces(make_case(c, &*a.response, Base::both));
}

TEST(FloquetAdjoint, BoxBeamBladeMatchesDirect) {
  const auto c = input::read_case(test::source_path("cases/boxbeam.toml"));
  const auto a = pipeline::run(c, {true, false});
  check_pieces(make_case(c, &*a.response, Base::both));
}

// Root springs, lag damper, modal damping, precone, offsets, extra stability modes, Drees inflow.
TEST(FloquetAdjoint, ArticulatedDampedBladeMatchesDirect) {
  const AdjointCase s = make_case(articulated_case(), nullptr, Base::both);
  check_pieces(s);
  // The root springs, lag damper and modal damping reach the hinge rows and frequencies.
  const auto adj = sensitivity::floquet_root_adjoint(*s.pm, s.floquet, {"1L", "1F"});
  for (const auto& r : adj) {
    EXPECT_GT(r.model_real.root_dv.norm(), 0.0) << r.label;
    EXPECT_GT(r.model_real.root_dw.norm(), 0.0) << r.label;
    EXPECT_GT(r.model_real.omega.norm(), 0.0) << r.label;
  }
}

// The pieces one at a time: the design alone, then only the harmonics or only the controls moving.
TEST(FloquetAdjoint, SeparatePiecesMatchDirect) {
  const auto c = input::read_case(test::source_path("cases/boxbeam.toml"));
  const auto a = pipeline::run(c, {true, false});
  if (kSanitized) {  // the harmonics' part runs the design's code too; both run separately in Release
    check_identity(make_case(c, &*a.response, Base::harmonics), 1e-9);
    return;
  }
  for (Base which : {Base::none, Base::harmonics, Base::controls})
    check_identity(make_case(c, &*a.response, which), 1e-9);
  for (Base which : {Base::none, Base::harmonics, Base::controls})
    check_identity(make_case(articulated_case(), nullptr, which), 1e-9);
}

// A 4-mode stability model (1L, 1F, 1T, 2L): the padded stability-coordinate Jet.
TEST(FloquetAdjoint, FourStabilityModesMatchDirect) {
  const auto c = input::read_case(test::source_path("cases/boxbeam.toml"));
  const auto a = pipeline::run(c, {true, false});
  const AdjointCase s = make_case(c, &*a.response, Base::both, 4);
  ASSERT_EQ(s.pm->size(), 4);
  check_identity(s, 1e-9);
}

TEST(FloquetAdjoint, RejectsUnknownLabel) {
  const auto c = input::read_case(test::source_path("cases/boxbeam.toml"));
  const AdjointCase s = make_case(c, nullptr, Base::none);
  EXPECT_THROW(sensitivity::floquet_root_adjoint(*s.pm, s.floquet, {"1L", "9Z"}), std::invalid_argument);
  EXPECT_TRUE(sensitivity::floquet_root_adjoint(*s.pm, s.floquet, {}).empty());
}

// Eight stability modes (24 stability coordinates, one chunk) and twelve (two chunks of 18): no
// limit on the modes; the adjoint still agrees with the direct method.
TEST(FloquetAdjoint, EightAndTwelveStabilityModesMatchDirect) {
  const auto c = input::read_case(test::source_path("cases/boxbeam.toml"));
  const auto a = pipeline::run(c, {true, false});
  for (int modes : {8, 12}) {
    const AdjointCase s = make_case(c, &*a.response, Base::both, modes);
    ASSERT_EQ(s.pm->size(), modes);
    check_identity(s, 1e-9);
  }
}
