// Structural model and rotating modes against published numbers (Lim & Chopra) and closed forms.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <numbers>
#include <set>

#include "rotoropt/section/design.hpp"
#include "rotoropt/structure/blade_structure.hpp"
#include "rotoropt/structure/modes.hpp"
#include "test_support.hpp"

using namespace rotoropt;

namespace {

structure::RotatingModes modes_of(const input::CaseInput& c) {
  const auto mesh = structure::make_blade_mesh(c);
  const auto model = section::make_section_model(c);
  const Eigen::VectorXd D = section::initial_design(c);
  const auto sec = section::element_sections<double>(model, D);
  return structure::rotating_modes(mesh, structure::assemble_structure<double>(mesh, sec));
}

double freq(const structure::RotatingModes& m, const std::string& label) {
  const int i = m.find(label);
  EXPECT_GE(i, 0) << "no mode " << label;
  return i >= 0 ? m.info[i].per_rev : 0.0;
}

}  // namespace

// Hodges & Rutkowski (1981), Wright et al. (1982): uniform rotating cantilever, first three flap modes.
TEST(RotatingBeam, HodgesRutkowskiFlapFrequencies) {
  const double lambdas[] = {1, 2, 3, 4, 6, 8, 10, 12};
  const double published[3][8] = {{3.6816, 4.1373, 4.7973, 5.5850, 7.3604, 9.2568, 11.2023, 13.1702},
                                  {22.1810, 22.6149, 23.3203, 24.2733, 26.8091, 29.9954, 33.6404, 37.6031},
                                  {61.8418, 62.2732, 62.9850, 63.9668, 66.6839, 70.2930, 74.6493, 79.6145}};
  for (int k = 0; k < 8; ++k) {
    const double lam = lambdas[k];
    // Stiff lag, torsion and axial so the first three flap modes are the family F.
    const auto c =
        test::uniform_case(20, 1.0, 1.0 / (lam * lam), 50.0 / (lam * lam), 1.0, 1e4, 0.01, 0.02, 0.0);
    const auto m = modes_of(c);
    for (int j = 0; j < 3; ++j) {
      const double got = freq(m, std::to_string(j + 1) + "F") * lam;
      EXPECT_NEAR(got / published[j][k] - 1.0, 0.0, 5e-4)
          << "lambda " << lam << " mode " << j + 1 << ": " << got;
    }
  }
}

// ω_T² = ω_NR² + (k_m2² − k_m1²)/k_m², ω_NR = (π/2) √(GJ / (m k_m²)), with k_A = 0.
TEST(RotatingBeam, TorsionClosedForm) {
  const double GJ = 0.00615, km1 = 0.0132, km2 = 0.0247;
  const auto c = test::uniform_case(20, 1.0, 0.0108, 0.0268, GJ, 1e4, km1, km2, 0.0);
  const double km_sq = km1 * km1 + km2 * km2;
  const double wnr = std::numbers::pi / 2 * std::sqrt(GJ / km_sq);
  const double expected = std::sqrt(wnr * wnr + (km2 * km2 - km1 * km1) / km_sq);
  EXPECT_NEAR(freq(modes_of(c), "1T") / expected - 1.0, 0.0, 2e-3);
}

// Paper (Lim & Chopra, generic blade): 1.13/rev flap, 0.70/rev lag, 4.47/rev torsion.
TEST(GenericBlade, BaselineFlapAndLagFrequencies) {
  const auto m = modes_of(test::generic_case(5));
  EXPECT_NEAR(freq(m, "1F") / 1.13 - 1.0, 0.0, 0.01);
  EXPECT_NEAR(freq(m, "1L") / 0.70 - 1.0, 0.0, 0.01);
}

// The paper's 4.47/rev is the torsion frequency without tension–torsion: with k_A = 0 we match it.
TEST(GenericBlade, TorsionWithoutTensionTorsionMatchesPaper) {
  auto c = test::generic_case(5);
  c.blade.properties.kA.values = {0.0};
  EXPECT_NEAR(freq(modes_of(c), "1T") / 4.47 - 1.0, 0.0, 0.005);
}

// With k_A = 0.029 the tension T(x) = (1 − x²)/2 stiffens torsion by T k_A² φ'². Rayleigh with the
// uniform-blade torsion mode sin(πx/2): Δω² = k_A² (π/2)² ∫(1 − x²) cos²(πx/2) dx / k_m²
// = k_A² (π²/4)(1/2 − 1/6 + 1/π²) / k_m²  (first order in the stiffening).
TEST(GenericBlade, TensionTorsionRaisesTorsionFrequencyAsRayleighPredicts) {
  auto c = test::uniform_case(20, 1.0, 0.0108, 0.0268, 0.00615, 1e4, 0.0132, 0.0247, 0.029);
  auto c0 = c;
  c0.blade.properties.kA.values = {0.0};
  const double kA = 0.029, km_sq = 0.0132 * 0.0132 + 0.0247 * 0.0247, pi = std::numbers::pi;
  const double dw2 = kA * kA * (pi * pi / 4) * (0.5 - 1.0 / 6.0 + 1.0 / (pi * pi)) / km_sq;
  const double w0 = freq(modes_of(c0), "1T");
  EXPECT_NEAR(freq(modes_of(c), "1T") / std::sqrt(w0 * w0 + dw2) - 1.0, 0.0, 1e-3);
}

TEST(GenericBlade, FiveAndTwentyElementsAgree) {
  const auto m5 = modes_of(test::generic_case(5));
  const auto m20 = modes_of(test::generic_case(20));
  for (int i = 0; i < 6; ++i) {
    const std::string label = m5.info[i].label;
    EXPECT_NEAR(freq(m5, label) / freq(m20, label) - 1.0, 0.0, 5e-3) << label;
  }
}

TEST(GenericBlade, ModesAreMassOrthonormal) {
  const auto c = test::generic_case(5);
  const auto mesh = structure::make_blade_mesh(c);
  const auto sec =
      section::element_sections<double>(section::make_section_model(c), section::initial_design(c));
  const auto sm = structure::assemble_structure<double>(mesh, sec);
  const auto m = structure::rotating_modes(mesh, sm);
  const Eigen::MatrixXd G = m.shapes.transpose() * sm.M * m.shapes;
  EXPECT_LT((G - Eigen::MatrixXd::Identity(G.rows(), G.cols())).cwiseAbs().maxCoeff(), 1e-9);
  const Eigen::MatrixXd Kg = m.shapes.transpose() * sm.K * m.shapes;
  EXPECT_LT((Kg - Eigen::MatrixXd(m.omega2.asDiagonal())).cwiseAbs().maxCoeff(),
            1e-8 * m.omega2.cwiseAbs().maxCoeff());
}

// The energies and labels of rotating_modes (banded M used sparse, overlap block by block) equal the
// dense definitions: Σ over same-family DOF pairs of φ_d M_de φ_e, and the assignment on Φᵀ M Ψ.
TEST(ModeLabels, SparseLabellingEqualsTheDenseDefinition) {
  auto c = test::generic_case(8);
  c.blade.properties.eg.values = {0.02};  // some flap–torsion coupling
  const auto mesh = structure::make_blade_mesh(c);
  const auto sec =
      section::element_sections<double>(section::make_section_model(c), section::initial_design(c));
  const auto sm = structure::assemble_structure<double>(mesh, sec);
  const auto m = structure::rotating_modes(mesh, sm);
  const int n = mesh.free_dofs;
  const Eigen::MatrixXd M = 0.5 * (sm.M + sm.M.transpose());
  for (int i = 0; i < n; ++i) {
    std::array<double, 4> e{};
    for (int d = 0; d < n; ++d)
      for (int f = 0; f < n; ++f)
        if (mesh.free_motion[d] == mesh.free_motion[f])
          e[static_cast<int>(mesh.free_motion[d])] += m.shapes(d, i) * M(d, f) * m.shapes(f, i);
    const double total = e[0] + e[1] + e[2] + e[3];
    for (int t = 0; t < 4; ++t)
      EXPECT_NEAR(m.info[i].energy_fraction[t], e[t] / total, 1e-12) << i << " " << t;
  }
  // The dominant family of each mode is its label's family wherever one family clearly dominates.
  for (int i = 0; i < n; ++i) {
    const auto& f = m.info[i].energy_fraction;
    const int top = static_cast<int>(std::max_element(f.begin(), f.end()) - f.begin());
    if (f[top] > 0.9) {
      EXPECT_EQ(static_cast<int>(m.info[i].motion), top) << m.info[i].label;
    }
  }
  // Each family holds as many modes as it has DOFs.
  std::array<int, 4> dofs{}, modes{};
  for (int d = 0; d < n; ++d) ++dofs[static_cast<int>(mesh.free_motion[d])];
  for (const auto& mi : m.info) ++modes[static_cast<int>(mi.motion)];
  EXPECT_EQ(dofs, modes);
}

// Labels stay attached to the same physical mode while a strong flap–torsion coupling (c.g. far
// ahead of the elastic axis, torsion brought down near 2F) grows: no label jumps between steps.
TEST(ModeLabels, FollowModesThroughStrongCoupling) {
  std::map<std::string, double> previous;
  for (int k = 0; k <= 20; ++k) {
    const double eg = 0.01 * k / 20.0;  // up to 0.18 c ahead of the elastic axis
    auto c = test::uniform_case(10, 1.0, 0.0108, 0.0268, 0.0018, 1e4, 0.008, 0.0247, 0.0, eg);
    const auto m = modes_of(c);
    std::set<std::string> seen;
    for (int i = 0; i < 8; ++i) {
      EXPECT_TRUE(seen.insert(m.info[i].label).second) << "duplicate label " << m.info[i].label;
      if (k > 0 && previous.count(m.info[i].label)) {
        EXPECT_NEAR(m.info[i].per_rev, previous[m.info[i].label], 0.15) << m.info[i].label << " at eg " << eg;
      }
    }
    for (int i = 0; i < 8; ++i) previous[m.info[i].label] = m.info[i].per_rev;
  }
}
