// Floquet stability (docs/model.md §7) against closed forms, an independent reference integration of the
// rigid flapping equation with periodic coefficients, and step refinement.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <map>
#include <numbers>
#include <set>

#include "reference/rigid_flap.hpp"
#include "rotoropt/input/case_input.hpp"
#include "rotoropt/pipeline/analysis.hpp"
#include "rotoropt/response/periodic_response.hpp"
#include "rotoropt/section/design.hpp"
#include "rotoropt/stability/floquet.hpp"
#include "test_support.hpp"

using namespace rotoropt;

namespace {

pipeline::Analysis analyze(const input::CaseInput& c) {
  return pipeline::run(c, {true, false});
}

stability::FloquetResult floquet(const pipeline::Analysis& a, int steps = 64, int modes = 6) {
  const stability::PerturbationModel pm(*a.blade, a.mesh, a.structure.modes, *a.response, modes);
  return stability::floquet_stability(pm, {modes, steps});
}

// Articulated, very stiff blade (zero hinge offset, stiff lag hinge): rigid flapping with
// ν² = 1 + K_β / I_b, I_b = 1/3.
input::CaseInput rigid_blade(double nu, double mu, double theta0_deg, double theta1s_deg, double lambda) {
  auto c = test::uniform_case(5, 1.0, 100.0, 100.0, 100.0, 1e4, 0.005, 0.01, 0.0);
  c.rotor.root = input::RootType::articulated;
  c.rotor.flap_spring = (nu * nu - 1.0) / 3.0;
  c.rotor.lag_spring = 50.0;
  c.aero = input::AeroInput{};
  c.flight = input::FlightInput{mu, std::nullopt};
  input::TrimInput t;
  t.type = input::TrimType::prescribed;
  t.theta0_deg = theta0_deg;
  t.theta1c_deg = 0.0;
  t.theta1s_deg = theta1s_deg;
  t.shaft_tilt_deg = 0.0;
  t.inflow_ratio = lambda;
  c.trim = t;
  return c;
}

}  // namespace

// Hover, zero pitch: β'' + (γ/8) β' + ν² β = 0, roots −γ/16 ± i √(ν² − (γ/16)²) (rigid blade, γ = Lock
// number).
TEST(Floquet, HoverRigidFlapRootsMatchClosedForm) {
  const double gamma = 5.5;
  for (double nu : {1.0, 1.1}) {
    const pipeline::Analysis a = analyze(rigid_blade(nu, 0.0, 0.0, 0.0, 0.0));
    const auto f = floquet(a);
    const auto* root = f.find("1F");
    ASSERT_NE(root, nullptr);
    const double re = -gamma / 16.0, im = std::sqrt(nu * nu - re * re);
    EXPECT_NEAR(root->real / re, 1.0, 0.005) << "nu " << nu;
    EXPECT_NEAR(root->imag / im, 1.0, 0.005) << "nu " << nu;
  }
}

// Forward flight: the flap exponent equals that of an independent RK4 integration of the rigid
// flapping equation with periodic coefficients (tests/reference/rigid_flap.hpp); the frequency is
// defined modulo 1/rev, so compare the fractional parts.
TEST(Floquet, ForwardFlightRigidFlapMatchesReferenceIntegration) {
  for (double nu : {1.0, 1.1}) {
    const pipeline::Analysis a = analyze(rigid_blade(nu, 0.3, 8.0, -4.0, 0.04));
    const auto f = floquet(a);
    const auto* root = f.find("1F");
    ASSERT_NE(root, nullptr);
    const auto ref = rotoropt_ref::rigid_flap_floquet(5.5, nu * nu, 0.3, 4000);
    EXPECT_NEAR(root->real / ref.s1.real(), 1.0, 0.005) << "nu " << nu;
    const double frac = root->imag - std::floor(root->imag), rf = std::abs(ref.s1.imag());
    const double d = std::min({std::abs(frac - rf), std::abs(frac - (1 - rf)), std::abs(frac + rf - 1)});
    EXPECT_LT(d, 0.005) << "nu " << nu << ": " << root->imag << " vs ±" << rf << " mod 1";
  }
}

// Accuracy control: doubling the Magnus steps moves every α_k by less than 1e-6; the eigenvectors
// satisfy Φ x = λ x and y_kᵀ x_j = δ_kj (Eq. 10's normalisation).
TEST(Floquet, TransitionMatrixConvergedAndEigenvectorsNormalised) {
  const pipeline::Analysis a = analyze(input::read_case(test::source_path("cases/boxbeam.toml")));
  const auto f1 = floquet(a, 64), f2 = floquet(a, 128);
  ASSERT_EQ(f1.roots.size(), 6u);
  for (std::size_t k = 0; k < f1.roots.size(); ++k) {
    EXPECT_EQ(f1.roots[k].label, f2.roots[k].label);
    EXPECT_LT(std::abs(f1.roots[k].real - f2.roots[k].real), 1e-6) << f1.roots[k].label;
    EXPECT_NEAR(f1.roots[k].imag, f2.roots[k].imag, 1e-6) << f1.roots[k].label;
  }
  const Eigen::MatrixXcd Phi = f1.transition.cast<std::complex<double>>();
  const Eigen::MatrixXcd yx = f1.left.transpose() * f1.right;
  EXPECT_LT((yx - Eigen::MatrixXcd::Identity(yx.rows(), yx.cols())).cwiseAbs().maxCoeff(), 1e-9);
  for (int k = 0; k < f1.right.cols(); ++k)
    EXPECT_LT((Phi * f1.right.col(k) - f1.multipliers[k] * f1.right.col(k)).norm(),
              1e-9 * f1.right.col(k).norm());
  // Every root continues its mode: frequencies near the rotating ones, labels unique.
  for (std::size_t k = 0; k < f1.roots.size(); ++k)
    EXPECT_NEAR(f1.roots[k].imag, f1.omega[k], 0.6) << f1.roots[k].label;
}

// Box-beam baseline of the same order as the paper (Table 3, iteration 0: −0.0221, −0.3274, −0.1882);
// μ and the inflow model are not given by the paper, so this bounds the order, not the digits.
TEST(Floquet, BoxBeamBaselineRootsOfThePapersOrder) {
  const pipeline::Analysis a = analyze(input::read_case(test::source_path("cases/boxbeam.toml")));
  const auto f = floquet(a);
  const std::pair<const char*, double> paper[] = {{"1L", -0.0221}, {"1F", -0.3274}, {"1T", -0.1882}};
  for (auto [label, alpha] : paper) {
    const auto* root = f.find(label);
    ASSERT_NE(root, nullptr) << label;
    EXPECT_LT(root->real, 0.0) << label;
    EXPECT_NEAR(root->real / alpha, 1.0, 0.5) << label << " " << root->real;
    std::printf("%s: alpha %.4f (paper %.4f), omega %.4f/rev\n", label, root->real, alpha, root->imag);
  }
}

// Modal viscous structural damping ζ adds −ζ ω to a lightly damped root's α.
TEST(Floquet, StructuralDampingAddsToTheLagRoot) {
  auto c = input::read_case(test::source_path("cases/boxbeam.toml"));
  const auto f0 = floquet(analyze(c));
  c.analysis.structural_damping = 0.01;
  const pipeline::Analysis a = analyze(c);
  const auto f1 = floquet(a);
  const double w = f0.find("1L")->imag;
  EXPECT_NEAR((f1.find("1L")->real - f0.find("1L")->real) / (-0.01 * w), 1.0, 0.1);
}

// Identification follows the roots while the design moves: scaling GJ from 0.5 to 1.5 drives the
// torsion root from about 3.4 to 5.5/rev, past the second flap (3.4) and second lag (4.3/rev)
// modes; every label stays on a root near its mode's rotating frequency that moves continuously.
TEST(Floquet, IdentificationFollowsRootsThroughAFrequencyCrossing) {
  auto c = input::read_case(test::source_path("cases/generic.toml"));
  std::map<std::string, double> previous;
  for (int k = 0; k <= 10; ++k) {
    c.design.GJ_scale.assign(c.blade.elements, 0.5 + 0.1 * k);
    const auto f = floquet(analyze(c), 32);
    std::set<std::string> seen;
    for (std::size_t j = 0; j < f.roots.size(); ++j) {
      const auto& r = f.roots[j];
      EXPECT_TRUE(seen.insert(r.label).second) << r.label;
      EXPECT_NEAR(r.imag, f.omega[j], 0.3) << r.label << " at GJ scale " << 0.5 + 0.1 * k;
      if (previous.count(r.label)) {
        EXPECT_NEAR(r.imag, previous[r.label], 0.08 * r.imag + 0.05)
            << r.label << " at GJ scale " << 0.5 + 0.1 * k;
      }
      previous[r.label] = r.imag;
    }
  }
  EXPECT_GT(previous["1T"], 5.0);
}
