// Design derivatives of the structural matrices (Jet) against central finite differences, and the
// section stage: box-beam formulas (Eq. 16-18) and autorotational inertia (Eq. 6).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "gradient_checker.hpp"
#include "rotoropt/core/jet.hpp"
#include "rotoropt/section/design.hpp"
#include "rotoropt/structure/blade_structure.hpp"
#include "rotoropt/structure/modes.hpp"
#include "test_support.hpp"

using namespace rotoropt;
using J1 = Jet<1>;

namespace {

// A section with every coupling switched on, so that every term of the element is exercised.
section::SectionProperties<double> coupled_section() {
  return {1.1, 0.011, 0.027, 0.006, 900.0, 0.013, 0.025, 0.03, 0.004, -0.002};
}

structure::ElementGeometry twisted_element() {
  return {0.2, 0.4, -0.05, -0.12};
}

double max_abs(const Eigen::MatrixXd& A) {
  return A.cwiseAbs().maxCoeff();
}

// Central-difference tolerance: truncation (relative) plus the round-off of differencing entries
// of size |A| with step h.
double fd_tolerance(const Eigen::MatrixXd& dA_fd, const Eigen::MatrixXd& A, double h) {
  return 1e-6 * std::max(1.0, max_abs(dA_fd)) + 50 * 2.2e-16 * max_abs(A) / h;
}

// K and M side by side, as one vector of functions for the gradient checker.
Eigen::VectorXd flatten(const Eigen::MatrixXd& K, const Eigen::MatrixXd& M) {
  Eigen::VectorXd v(K.size() + M.size());
  v << K.reshaped(), M.reshaped();
  return v;
}

template <int R, int C>
Eigen::MatrixXd value_part(const Eigen::Matrix<J1, R, C>& A) {
  Eigen::MatrixXd out(A.rows(), A.cols());
  for (int i = 0; i < A.rows(); ++i)
    for (int j = 0; j < A.cols(); ++j) out(i, j) = A(i, j).a;
  return out;
}
template <int R, int C>
Eigen::MatrixXd derivative_part(const Eigen::Matrix<J1, R, C>& A) {
  Eigen::MatrixXd out(A.rows(), A.cols());
  for (int i = 0; i < A.rows(); ++i)
    for (int j = 0; j < A.cols(); ++j) out(i, j) = A(i, j).v[0];
  return out;
}

}  // namespace

// dK_e/dp and dM_e/dp for every section property p and for the outboard tension.
TEST(ElementDerivatives, EverySectionPropertyMatchesCentralDifferences) {
  const structure::RotorGeometry rotor{0.05, 2.5 * std::numbers::pi / 180.0};
  const auto g = twisted_element();
  const double T0 = 0.3;
  const auto base = coupled_section();
  Eigen::MatrixXd analytic;
  for (int p = 0; p <= section::SectionProperties<double>::size; ++p) {  // last: the tension
    auto sj = base.cast<J1>();
    J1 Tj(T0);
    if (p < base.size)
      sj[p] = J1(base[p], 0);
    else
      Tj = J1(T0, 0);
    const auto em = structure::beam_element_matrices<J1>(g, rotor, sj, Tj);
    const double x = p < base.size ? base[p] : T0;
    const double h = 1e-6 * std::max(std::abs(x), 1.0);
    auto eval = [&](double delta) {
      auto s = base;
      double T = T0;
      if (p < base.size)
        s[p] += delta;
      else
        T += delta;
      return structure::beam_element_matrices<double>(g, rotor, s, T);
    };
    const auto ep = eval(h), emn = eval(-h);
    const Eigen::MatrixXd dK_fd = (ep.K - emn.K) / (2 * h), dM_fd = (ep.M - emn.M) / (2 * h);
    const std::string name = p < base.size ? std::string(base.names[p]) : "tension";
    const Eigen::MatrixXd dK = derivative_part(em.K), dM = derivative_part(em.M);
    if (p == 0) analytic.resize(dK.size() + dM.size(), base.size + 1);
    EXPECT_LE(max_abs(dK - dK_fd), fd_tolerance(dK_fd, ep.K, h)) << name;
    EXPECT_LE(max_abs(dM - dM_fd), fd_tolerance(dM_fd, ep.M, h)) << name;
    EXPECT_GT(max_abs(dK) + max_abs(dM), 0.0) << name << " has no effect on the element";
    EXPECT_LT(max_abs(value_part(em.K) - structure::beam_element_matrices<double>(g, rotor, base, T0).K),
              1e-12);
    analytic.col(p) = flatten(dK, dM);
  }
  // The same derivatives through the step-choosing checker, entry by entry, every property at once.
  Eigen::VectorXd x(base.size + 1);
  for (int p = 0; p < base.size; ++p) x[p] = base[p];
  x[base.size] = T0;
  const auto f = [&](const Eigen::VectorXd& y) {
    auto s = base;
    for (int p = 0; p < base.size; ++p) s[p] = y[p];
    const auto e = structure::beam_element_matrices<double>(g, rotor, s, y[base.size]);
    return flatten(e.K, e.M);
  };
  // Each entry to 1e-6 of max(1, the largest entry of its matrix's derivatives), as above, or better.
  sensitivity::GradientCheckOptions options;
  options.tolerance = 1e-6;
  options.absolute_floor = test::block_floor(analytic, {analytic.rows() / 2, analytic.rows() / 2});
  EXPECT_GRADIENT_MATCHES_WITH(f, x, test::unit_or_magnitude(x), analytic, options);
}

// Assembled dK/dD and dM/dD for every design variable, generic and box-beam (chain rule Eq. 20-21).
TEST(AssembledDerivatives, EveryDesignVariableMatchesCentralDifferences) {
  for (auto c : {test::generic_case(3), test::boxbeam_case(3)}) {
    c.rotor.precone_deg = 2.0;
    c.blade.properties.twist_deg.values = {-8.0};
    const auto mesh = structure::make_blade_mesh(c);
    const auto model = section::make_section_model(c);
    const Eigen::VectorXd D = section::initial_design(c);
    Eigen::MatrixXd analytic;
    for (int j = 0; j < D.size(); ++j) {
      Eigen::Matrix<J1, Eigen::Dynamic, 1> Dj = D.cast<J1>();
      Dj[j] = J1(D[j], 0);
      const auto sm = structure::assemble_structure<J1>(mesh, section::element_sections<J1>(model, Dj));
      if (j == 0) analytic.resize(sm.K.size() + sm.M.size(), D.size());
      analytic.col(j) = flatten(derivative_part(sm.K), derivative_part(sm.M));
      const double h = 1e-6 * std::max(std::abs(D[j]), 1.0);
      auto eval = [&](double delta) {
        Eigen::VectorXd Dd = D;
        Dd[j] += delta;
        return structure::assemble_structure<double>(mesh, section::element_sections<double>(model, Dd));
      };
      const auto sp = eval(h), sn = eval(-h);
      const Eigen::MatrixXd dK_fd = (sp.K - sn.K) / (2 * h), dM_fd = (sp.M - sn.M) / (2 * h);
      const auto name = section::design_names(model)[j];
      EXPECT_LE(max_abs(derivative_part(sm.K) - dK_fd), fd_tolerance(dK_fd, sp.K, h)) << name;
      EXPECT_LE(max_abs(derivative_part(sm.M) - dM_fd), fd_tolerance(dM_fd, sp.M, h)) << name;
      EXPECT_GT(max_abs(dK_fd) + max_abs(dM_fd), 0.0) << name << " has no effect";
    }
    // The same through the step-choosing checker, entry by entry.
    const auto f = [&](const Eigen::VectorXd& y) {
      const auto s = structure::assemble_structure<double>(mesh, section::element_sections<double>(model, y));
      return flatten(s.K, s.M);
    };
    sensitivity::GradientCheckOptions options;
    options.tolerance = 1e-6;
    options.absolute_floor = test::block_floor(analytic, {analytic.rows() / 2, analytic.rows() / 2});
    options.variable_names = section::design_names(model);
    EXPECT_GRADIENT_MATCHES_WITH(f, D, test::unit_or_magnitude(D), analytic, options);
  }
}

// Eq. (16): thin-walled box, wall by wall, and Bredt's formula (17), independent of the code's form.
TEST(BoxBeam, StiffnessFormulasMatchThinWallIntegrals) {
  const double E = 10.5e6, G = 2.6e6, b = 3.0, h = 1.2, tb = 0.3, th = 0.3;
  const auto d = section::box_beam_dimensional(E, G, b, h, tb, th);
  // Flanges (width b, thickness t_b) at ζ = ±h/2 and webs (height h, thickness t_h) at η = ±b/2.
  const double Iy = 2 * (b * tb) * (h / 2) * (h / 2) + 2 * th * h * h * h / 12;
  const double Iz = 2 * (h * th) * (b / 2) * (b / 2) + 2 * tb * b * b * b / 12;
  const double enclosed = b * h, contour = 2 * b / tb + 2 * h / th;
  EXPECT_NEAR(d.EIy / (E * Iy), 1.0, 1e-12);
  EXPECT_NEAR(d.EIz / (E * Iz), 1.0, 1e-12);
  EXPECT_NEAR(d.GJ / (G * 4 * enclosed * enclosed / contour), 1.0, 1e-12);
  EXPECT_NEAR(d.EA / (E * (2 * b * tb + 2 * h * th)), 1.0, 1e-12);
  EXPECT_NEAR(d.area, 2.52, 1e-12);  // Eq. (18) at Table 2
}

// Nondimensional baseline box beam: m0 is the baseline spar mass, so m_s = 1 (docs/model.md §2).
TEST(BoxBeam, BaselineNondimensionalSection) {
  const auto c = test::boxbeam_case();
  const auto model = section::make_section_model(c);
  const auto sec = section::element_sections<double>(model, section::baseline_design(c));
  const double rho = 0.08 / 386.08858, m0 = rho * 2.52, omega = 360 * 2 * std::numbers::pi / 60, R = 193.0;
  EXPECT_NEAR(model.box.m0 / m0, 1.0, 1e-12);
  EXPECT_NEAR(sec[0].mass, 1.0, 1e-12);
  EXPECT_NEAR(sec[0].EIy / (10.5e6 * 1.2 * 1.2 / 6 * (3 * 3.0 * 0.3 + 1.2 * 0.3) /
                            (m0 * omega * omega * std::pow(R, 4))),
              1.0, 1e-12);
  EXPECT_NEAR(sec[0].EA / (10.5e6 * 2.52 / (m0 * omega * omega * R * R)), 1.0, 1e-12);
}

// Paper Table 2 text: 0.73/rev lag, 1.10/rev flap, 4.25/rev torsion (the reference values tested:
// 0.729, 1.101, 4.251).
TEST(BoxBeam, BaselineFrequencies) {
  const auto c = test::boxbeam_case();
  const auto mesh = structure::make_blade_mesh(c);
  const auto sec =
      section::element_sections<double>(section::make_section_model(c), section::initial_design(c));
  const auto m = structure::rotating_modes(mesh, structure::assemble_structure<double>(mesh, sec));
  EXPECT_NEAR(m.info[m.find("1L")].per_rev / 0.729, 1.0, 0.03);
  EXPECT_NEAR(m.info[m.find("1F")].per_rev / 1.101, 1.0, 0.03);
  EXPECT_NEAR(m.info[m.find("1T")].per_rev / 4.251, 1.0, 0.03);
}

// Eq. (6), corrected: 1 % non-structural mass on a uniform blade gives I/I_b = 1.01 (Table 3, it. 0).
TEST(Autorotation, RatioOfInitialToBaselineDesign) {
  for (auto c : {test::generic_case(), test::boxbeam_case()}) {
    const auto mesh = structure::make_blade_mesh(c);
    const auto model = section::make_section_model(c);
    const double I = structure::autorotation_inertia<double>(
        mesh, section::element_sections<double>(model, section::initial_design(c)));
    const double Ib = structure::autorotation_inertia<double>(
        mesh, section::element_sections<double>(model, section::baseline_design(c)));
    EXPECT_NEAR(Ib, 1.0 / 3.0, 1e-12);  // ∫ m r² dr with m = 1, e = 0
    EXPECT_NEAR(I / Ib, 1.010, 1e-12);
  }
}
