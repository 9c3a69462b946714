// The modal residual of the response against the structural model and finite differences.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "rotoropt/response/modal_residual.hpp"
#include "rotoropt/section/design.hpp"
#include "test_support.hpp"

using namespace rotoropt;

namespace {

struct Setup {
  structure::BladeMesh mesh;
  structure::StructureResult structure;
  response::BladeModel model;
};

Setup setup(const input::CaseInput& c, int modes) {
  Setup s;
  s.mesh = structure::make_blade_mesh(c);
  const auto sec =
      section::element_sections<double>(section::make_section_model(c), section::initial_design(c));
  s.structure = structure::analyze_structure(s.mesh, sec);
  s.model = response::make_blade_model(c, s.mesh, s.structure, sec, modes);
  return s;
}

input::CaseInput with_flight(input::CaseInput c) {
  c.flight = input::FlightInput{};
  return c;
}

}  // namespace

// In vacuum, at zero pitch and zero deflection, the linearized modal equations are the rotating
// free-vibration problem of Eq. (5): ∂r/∂p = diag(ω²), ∂r/∂p̈ = I (independent derivations:
// energy-based element matrices versus virtual work of the exact kinematics), with pretwist or
// with precone (not both: the element's tension omits an O(β_p e_g θ) term).
TEST(ModalResidual, LinearizationInVacuumIsTheRotatingModes) {
  struct Variant {
    input::CaseInput c;
    double twist_deg, precone_deg;
  };
  for (auto [c, twist, precone] :
       {Variant{test::generic_case(5), -8.0, 0.0}, Variant{test::boxbeam_case(5), -8.0, 0.0},
        Variant{test::generic_case(5), 0.0, 4.0}, Variant{test::boxbeam_case(5), 0.0, 6.0}}) {
    c = with_flight(c);
    c.blade.properties.eg.values = {0.003};
    c.blade.properties.twist_deg.values = {twist};
    c.rotor.precone_deg = precone;
    c.rotor.hub_offset = 0.05;
    auto s = setup(c, 8);
    s.model.aero.lock_number = 0.0;
    const int m = s.model.basis.modes;
    const Eigen::VectorXd z = Eigen::VectorXd::Zero(m);
    for (double psi : {0.0, 1.0}) {
      const auto ev =
          response::evaluate_blade(s.model, z, z, z, Eigen::Matrix<double, 5, 1>::Zero(), psi, true);
      Eigen::MatrixXd K = s.model.basis.omega.array().square().matrix().asDiagonal();
      const double scale = K.maxCoeff();
      EXPECT_LT((ev.jac->r_p - K).cwiseAbs().maxCoeff(), 1e-9 * scale) << "precone " << precone << "\n"
                                                                       << ev.jac->r_p << "\n\n"
                                                                       << K;
      EXPECT_LT((ev.jac->r_a - Eigen::MatrixXd::Identity(m, m)).cwiseAbs().maxCoeff(), 1e-9);
      // Gyroscopic (Coriolis) coupling is skew-symmetric.
      EXPECT_LT((ev.jac->r_v + ev.jac->r_v.transpose()).cwiseAbs().maxCoeff(), 1e-9);
    }
  }
}

// Every Jacobian block against central differences of the same residual, in forward flight with
// aerodynamics, at a deflected, moving state.
TEST(ModalResidual, JacobianMatchesCentralDifferences) {
  auto c = with_flight(test::generic_case(5));
  c.blade.properties.eg.values = {0.002};
  c.blade.properties.eA.values = {0.001};
  c.blade.properties.twist_deg.values = {-6.0};
  c.rotor.precone_deg = 2.0;
  c.rotor.hub_offset = 0.04;
  for (auto inflow : {input::InflowModel::uniform, input::InflowModel::drees}) {
    c.aero->inflow = inflow;
    auto s = setup(c, 8);
    const int m = s.model.basis.modes;
    Eigen::VectorXd p(m), pd(m), pdd(m);
    for (int k = 0; k < m; ++k)
      p[k] = 0.01 * std::sin(1.0 + k), pd[k] = 0.02 * std::cos(2.0 + k), pdd[k] = 0.01 * std::sin(3.0 * k);
    Eigen::Matrix<double, 5, 1> ctl;
    ctl << 0.14, 0.02, -0.07, 0.05, 0.06;
    const double psi = 2.2;
    const auto ev = response::evaluate_blade(s.model, p, pd, pdd, ctl, psi, true);
    auto check = [&](const Eigen::MatrixXd& Jr, const Eigen::MatrixXd& Jroot, auto perturb, int n,
                     const char* what) {
      for (int j = 0; j < n; ++j) {
        const double h = 1e-6;
        const auto a = perturb(j, h), b = perturb(j, -h);
        const Eigen::VectorXd dr = (a.r - b.r) / (2 * h);
        const Eigen::VectorXd droot = (a.root - b.root) / (2 * h);
        EXPECT_LT((Jr.col(j) - dr).cwiseAbs().maxCoeff(), 1e-6 * std::max(1.0, dr.cwiseAbs().maxCoeff()))
            << what << j;
        EXPECT_LT((Jroot.col(j) - droot).cwiseAbs().maxCoeff(),
                  1e-6 * std::max(1.0, droot.cwiseAbs().maxCoeff()))
            << what << j;
      }
    };
    auto eval = [&](const Eigen::VectorXd& a, const Eigen::VectorXd& b, const Eigen::VectorXd& cc,
                    const Eigen::Matrix<double, 5, 1>& k) {
      return response::evaluate_blade(s.model, a, b, cc, k, psi, false);
    };
    check(
        ev.jac->r_p, ev.jac->root_p,
        [&](int j, double h) {
          Eigen::VectorXd q = p;
          q[j] += h;
          return eval(q, pd, pdd, ctl);
        },
        m, "p");
    check(
        ev.jac->r_v, ev.jac->root_v,
        [&](int j, double h) {
          Eigen::VectorXd q = pd;
          q[j] += h;
          return eval(p, q, pdd, ctl);
        },
        m, "pd");
    check(
        ev.jac->r_a, ev.jac->root_a,
        [&](int j, double h) {
          Eigen::VectorXd q = pdd;
          q[j] += h;
          return eval(p, pd, q, ctl);
        },
        m, "pdd");
    check(
        ev.jac->r_c, ev.jac->root_c,
        [&](int j, double h) {
          auto k = ctl;
          k[j] += h;
          return eval(p, pd, pdd, k);
        },
        5, "controls");
    // The value path with and without the Jacobian agree.
    const auto ev0 = eval(p, pd, pdd, ctl);
    EXPECT_LT((ev0.r - ev.r).cwiseAbs().maxCoeff(), 1e-12);
  }
}

// The Floquet samples' K, C, M (modal_tangent, the kernel chained to a subset R of the modes) against
// central differences of the modal residual in those modes, on a hingeless blade (precone, offsets,
// Drees inflow) and on the articulated test blade (root springs, lag damper, structural damping).
TEST(ModalResidual, ModalTangentOnAModeSubsetMatchesCentralDifferences) {
  auto hingeless = with_flight(test::generic_case(5));
  hingeless.blade.properties.eg.values = {0.002};
  hingeless.blade.properties.twist_deg.values = {-6.0};
  hingeless.rotor.precone_deg = 2.0;
  hingeless.aero->inflow = input::InflowModel::drees;
  for (const input::CaseInput& c : {hingeless, test::articulated_case()}) {
    auto s = setup(c, 8);
    const int m = s.model.basis.modes;
    const std::vector<int> R = {0, 2, 3, 5};
    Eigen::VectorXd p(m), pd(m), pdd(m);
    for (int k = 0; k < m; ++k)
      p[k] = 0.01 * std::sin(1.0 + k), pd[k] = 0.02 * std::cos(2.0 + k), pdd[k] = 0.01 * std::sin(3.0 * k);
    Eigen::Matrix<double, 5, 1> ctl;
    ctl << 0.14, 0.02, -0.07, 0.05, 0.06;
    const double psi = 2.2;
    const response::ModalTangent t = response::modal_tangent(s.model, p, pd, pdd, ctl, psi, R);
    const int n = static_cast<int>(R.size());
    ASSERT_EQ(t.K.rows(), n);
    for (int which = 0; which < 3; ++which)
      for (int j = 0; j < n; ++j) {
        const double h = 1e-6;
        Eigen::VectorXd a[3] = {p, pd, pdd}, b[3] = {p, pd, pdd};
        a[which][R[j]] += h, b[which][R[j]] -= h;
        const auto ra = response::evaluate_blade(s.model, a[0], a[1], a[2], ctl, psi, false).r;
        const auto rb = response::evaluate_blade(s.model, b[0], b[1], b[2], ctl, psi, false).r;
        const Eigen::MatrixXd& T = which == 0 ? t.K : which == 1 ? t.C : t.M;
        for (int i = 0; i < n; ++i) {
          const double fd = (ra[R[i]] - rb[R[i]]) / (2 * h);
          EXPECT_NEAR(T(i, j), fd, 1e-6 * std::max(1.0, std::abs(fd))) << which << " " << i << " " << j;
        }
      }
  }
}
