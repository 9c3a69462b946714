// Second-order section kinematics (docs/model.md, "Kinematics ordering"). The rigid blade against
// exact-kinematics references (tests/reference/exact_rigid_blade.hpp): flapping in forward flight (tip
// harmonics, and the error falling as θ⁵), flap–lag in hover (Floquet roots); and, for a bent blade, the
// section velocities and resolved airloads against the exact rotation of the section frame (error ~ ε³).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>

#include "reference/exact_rigid_blade.hpp"
#include "rotoropt/core/quadrature.hpp"
#include "rotoropt/hubloads/hub_loads.hpp"
#include "rotoropt/input/case_input.hpp"
#include "rotoropt/pipeline/analysis.hpp"
#include "rotoropt/response/blade_section.hpp"
#include "rotoropt/stability/floquet.hpp"
#include "test_support.hpp"

using namespace rotoropt;

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

// Articulated stiff blade, hinges on the axis: EI_y = EI_z = GJ = 100, root springs
// K_β = (ν_β² − 1) I_b and K_ζ = ν_ζ² I_b (I_b = 1/3, no centrifugal lag stiffness at e = 0), a chord
// small enough that the pitch-rate lift and moment vanish; prescribed collective and inflow.
input::CaseInput stiff_blade(double nu_beta, double nu_zeta, double gamma, double cd0, double mu,
                             double theta0_deg, double lambda) {
  auto c = test::uniform_case(5, 1.0, 100.0, 100.0, 100.0, 1e4, 0.005, 0.01, 0.0);
  c.rotor.root = input::RootType::articulated;
  c.rotor.flap_spring = (nu_beta * nu_beta - 1.0) / 3.0;
  c.rotor.lag_spring = nu_zeta * nu_zeta / 3.0;
  c.aero = input::AeroInput{};
  c.aero->lock_number = gamma;
  c.aero->cd0 = cd0;
  c.aero->chord = 1e-5;
  c.flight = input::FlightInput{mu, std::nullopt};
  input::TrimInput t;
  t.type = input::TrimType::prescribed;
  t.theta0_deg = theta0_deg;
  t.theta1c_deg = t.theta1s_deg = t.shaft_tilt_deg = 0.0;
  t.inflow_ratio = lambda;
  c.trim = t;
  return c;
}

// Flapping case (flapping in forward flight): ν_β = 1, a stiff lag hinge (ν_ζ ≈ 12), no drag (it does not
// enter the reference's flap moment), γ = 5.5, μ = 0.3.
input::CaseInput flapping_case(double theta0_deg, double lambda) {
  return stiff_blade(1.0, std::sqrt(150.0), 5.5, 0.0, 0.3, theta0_deg, lambda);
}

struct TipHarmonics {
  double mean, c1, s1;
};

TipHarmonics rotoropt_tip(const input::CaseInput& c) {
  const pipeline::Analysis a = pipeline::run(c, {true, false});
  const Eigen::MatrixXd tip = hubloads::tip_response(*a.blade, *a.response, 3);
  return {tip(0, 0), tip(0, 1), tip(0, 2)};
}

TipHarmonics exact_tip(double theta0_deg, double lambda) {
  rotoropt_ref::exact::FlapCase P;
  P.gamma = 5.5;
  P.mu = 0.3;
  P.lambda = lambda;
  P.theta0 = theta0_deg * kDeg;
  const auto o = rotoropt_ref::exact::flap_orbit(P);
  return {o.tip(0, true), o.tip(1, true), o.tip(1, false)};
}

}  // namespace

// Flapping in forward flight: every tip harmonic of the articulated stiff blade within 1 % of the
// exact-kinematics rigid blade, λ = 0 and 0.04, θ0 = 2°, 4°, 8° (with the cubic slope terms not ordered
// consistently: sin 1/rev 13 % off at 8°, λ = 0).
TEST(KinematicsRigidFlap, TipHarmonicsMatchExactKinematics) {
  for (double lambda : {0.0, 0.04})
    for (double th : {2.0, 4.0, 8.0}) {
      const TipHarmonics r = rotoropt_tip(flapping_case(th, lambda)), e = exact_tip(th, lambda);
      std::printf(
          "lambda %.2f theta0 %.0f: mean %.6f (exact %.6f, %+.4f %%) cos %.6f (%.6f, %+.4f %%) "
          "sin %.6f (%.6f, %+.4f %%)\n",
          lambda, th, r.mean, e.mean, 100 * (r.mean / e.mean - 1), r.c1, e.c1, 100 * (r.c1 / e.c1 - 1), r.s1,
          e.s1, 100 * (r.s1 / e.s1 - 1));
      EXPECT_NEAR(r.mean / e.mean, 1.0, 0.01) << "mean, lambda " << lambda << " theta0 " << th;
      EXPECT_NEAR(r.c1 / e.c1, 1.0, 0.01) << "cos 1/rev, lambda " << lambda << " theta0 " << th;
      EXPECT_NEAR(r.s1 / e.s1, 1.0, 0.01) << "sin 1/rev, lambda " << lambda << " theta0 " << th;
    }
}

// Flapping in forward flight, the order: the departure from the exact rigid blade is odd in θ (θ → −θ with λ
// = 0 flips the motion), so after the linear-limit discretisation error d (measured at θ0 = 0.5°) it falls as
// θ⁵ if every cubic term is exact, as θ³ if not. The relative error e(θ) − d then scales as θ⁴:
// doubling θ0 from 8° to 16° must multiply it by more than 2^3.5 (a θ³ error would give 2²).
TEST(KinematicsRigidFlap, ErrorFallsAsThetaToTheFifth) {
  auto rel = [](double th) {
    const TipHarmonics r = rotoropt_tip(flapping_case(th, 0.0)), e = exact_tip(th, 0.0);
    return std::array<double, 3>{r.mean / e.mean - 1, r.c1 / e.c1 - 1, r.s1 / e.s1 - 1};
  };
  const auto d = rel(0.5), e8 = rel(8.0), e16 = rel(16.0);
  const char* name[3] = {"mean", "cos", "sin"};
  for (int k = 0; k < 3; ++k) {
    const double a8 = std::abs(e8[k] - d[k]), a16 = std::abs(e16[k] - d[k]);
    std::printf("%s: rel. error d %.2e, 8 deg %.2e, 16 deg %.2e, exponent of the absolute error %.2f\n",
                name[k], d[k], e8[k] - d[k], e16[k] - d[k], 1.0 + std::log2(a16 / a8));
    EXPECT_GT(std::log2(a16 / a8), 3.5) << name[k];
    EXPECT_LT(a8, 0.005) << name[k];
  }
}

// Flap–lag in hover: rigid flap–lag blade (ν_β = 1.15, ν_ζ = 0.7 and 1.4, γ = 5, c_d0 = 0.01,
// λ = 0.05): rotoropt's Floquet 1L and 1F roots against the exact hinge kinematics (lag, then flap),
// equilibrium and numerical linearization inside the reference. Lag damping within 2 %, flap 1 %.
TEST(KinematicsFlapLag, HoverRootsMatchExactHingeKinematics) {
  const double nu_beta = 1.15;
  for (double nu_zeta : {0.7, 1.4})
    for (double th : {0.0, 4.0, 8.0, 12.0}) {
      const auto c = stiff_blade(nu_beta, nu_zeta, 5.0, 0.01, 0.0, th, 0.05);
      const pipeline::Analysis a = pipeline::run(c, {true, false});
      const stability::PerturbationModel pm(*a.blade, a.mesh, a.structure.modes, *a.response, 6);
      const auto f = stability::floquet_stability(pm, {6, 64});
      rotoropt_ref::exact::FlapLagCase P;
      P.gamma = 5.0;
      P.cl_alpha = c.aero->cl_alpha;
      P.cd0 = 0.01;
      P.lambda = 0.05;
      P.theta = th * kDeg;
      P.K_beta = c.rotor.flap_spring;
      P.K_zeta = c.rotor.lag_spring;
      const auto ref = P.roots();
      const auto *lag = f.find("1L"), *flap = f.find("1F");
      ASSERT_NE(lag, nullptr);
      ASSERT_NE(flap, nullptr);
      std::printf(
          "nu_zeta %.1f theta0 %4.1f: beta0 %.5f zeta0 %+.5f | 1L %.6f (exact %.6f, %+.3f %%) "
          "omega %.4f (%.4f) | 1F %.6f (%.6f, %+.3f %%) omega %.4f (%.4f)\n",
          nu_zeta, th, ref.q0[1], ref.q0[0], lag->real, ref.lag.real(),
          100 * (lag->real / ref.lag.real() - 1), lag->imag, ref.lag.imag(), flap->real, ref.flap.real(),
          100 * (flap->real / ref.flap.real() - 1), flap->imag, ref.flap.imag());
      EXPECT_NEAR(lag->real / ref.lag.real(), 1.0, 0.02) << "1L, nu_zeta " << nu_zeta << " theta0 " << th;
      EXPECT_NEAR(flap->real / ref.flap.real(), 1.0, 0.01) << "1F, nu_zeta " << nu_zeta << " theta0 " << th;
    }
}

// Bent blade, section velocities and airloads: prescribed deflections with slopes varying along the span,
// amplitude ε (v', w' ~ ε, with rates). u_T, u_P, u_R and the airload resolved to frame b (section_air, the
// path of section_loads) against the exact rotation of the section frame (lag ζ, then flap β,
// sin β = w', cos β sin ζ = v') and the exact foreshortening ∫ (√(1 − v'² − w'²) − 1). The
// relative error must fall as ε³ (a first-order frame leaves ε²), shown at three amplitudes.
TEST(KinematicsSection, BentBladeVelocitiesAndForcesMatchExactFrameToThirdOrder) {
  structure::RotorGeometry rotor;
  rotor.hub_offset = 0.1;
  aero::AeroModel am;  // uniform inflow, linear reverse flow, μ = 0.3
  const double psi = 1.1, theta = 8 * kDeg, lambda = 0.04, mu = am.advance_ratio;
  const response::Controls<double> ctl{theta, 0.0, 0.0, lambda, 0.0};
  // Shapes (per unit ε): v = 0.6x² − 0.3x³, w = 0.8x² + 0.4x³; rates v̇ = 0.2x² + 0.1x³, ẇ = −0.3x² + 0.2x³.
  auto field = [](double x, double a, double b) {
    return std::array<double, 2>{a * x * x + b * x * x * x, 2 * a * x + 3 * b * x * x};
  };
  auto gauss = [](double hi, const auto& f) {  // 8-point Gauss–Legendre on [0, hi]
    constexpr double xg[4] = {0.1834346424956498, 0.5255324099163290, 0.7966664774136267, 0.9602898564975363};
    constexpr double wg[4] = {0.3626837833783620, 0.3137066458778873, 0.2223810344533745, 0.1012285362903763};
    double s = 0.0;
    for (int i = 0; i < 4; ++i) s += wg[i] * (f(0.5 * hi * (1 - xg[i])) + f(0.5 * hi * (1 + xg[i])));
    return 0.5 * hi * s;
  };
  auto errors = [&](double eps) {
    std::array<double, 2> worst = {0.0, 0.0};  // velocities, forces
    for (double x : {0.3, 0.6, 0.9}) {
      const auto v = field(x, 0.6 * eps, -0.3 * eps), w = field(x, 0.8 * eps, 0.4 * eps);
      const auto vt = field(x, 0.2 * eps, 0.1 * eps), wt = field(x, -0.3 * eps, 0.2 * eps);
      auto slopes = [&](double xi) {
        return std::array<double, 4>{field(xi, 0.6 * eps, -0.3 * eps)[1], field(xi, 0.8 * eps, 0.4 * eps)[1],
                                     field(xi, 0.2 * eps, 0.1 * eps)[1], field(xi, -0.3 * eps, 0.2 * eps)[1]};
      };
      // rotoropt: second-order foreshortening and section frame.
      response::LocalState<double> st{};
      st.s.fill(0.0);
      st.s[response::kSv] = v[0], st.s[response::kSdv] = v[1], st.s[response::kSw] = w[0],
      st.s[response::kSdw] = w[1];
      st.v_t = vt[0], st.dv_t = vt[1], st.w_t = wt[0], st.dw_t = wt[1];
      st.uf = -0.5 * gauss(x, [&](double xi) {
        const auto s = slopes(xi);
        return s[0] * s[0] + s[1] * s[1];
      });
      st.uf_t = -gauss(x, [&](double xi) {
        const auto s = slopes(xi);
        return s[0] * s[2] + s[1] * s[3];
      });
      response::SectionPoint pt;
      pt.x = x;
      const auto axis = response::axis_position(pt, rotor, st);
      const auto air =
          response::section_air(pt, rotor, am, axis.R, v[1], w[1], ctl, TimeJet<double>(theta), psi);
      // Exact: inextensible axis, frame by the exact rotations.
      const double u = gauss(x, [&](double xi) {
        const auto s = slopes(xi);
        return std::sqrt(1 - s[0] * s[0] - s[1] * s[1]) - 1;
      });
      const double ut = -gauss(x, [&](double xi) {
        const auto s = slopes(xi);
        return (s[0] * s[2] + s[1] * s[3]) / std::sqrt(1 - s[0] * s[0] - s[1] * s[1]);
      });
      const Eigen::Vector3d R(rotor.hub_offset + x + u, v[0], w[0]), Rd(ut, vt[0], wt[0]);
      const Eigen::Vector3d W(mu * std::cos(psi) - (Rd[0] - R[1]), -mu * std::sin(psi) - (Rd[1] + R[0]),
                              -lambda - Rd[2]);
      const double sb = w[1], cb = std::sqrt(1 - sb * sb), sz = v[1] / cb, cz = std::sqrt(1 - sz * sz);
      const Eigen::Vector3d e1(cb * cz, cb * sz, sb), e2(-sz, cz, 0.0), e3(-sb * cz, -sb * sz, cb);
      const double uT = -W.dot(e2), uP = -W.dot(e3), uR = W.dot(e1);
      const auto A = aero::section_airloads<double>(am, uT, uP, uR, theta, 0.0);
      const Eigen::Vector3d F = A.Fx * e1 + A.Fy * e2 + A.Fz * e3;
      const double dvel = std::max({std::abs(air.uT - uT), std::abs(air.uP - uP), std::abs(air.uR - uR)});
      const double dF = (Eigen::Vector3d(air.Fb[0], air.Fb[1], air.Fb[2]) - F).norm();
      worst[0] = std::max(worst[0], dvel / W.norm());
      worst[1] = std::max(worst[1], dF / F.norm());
    }
    return worst;
  };
  const double amp[3] = {0.04, 0.08, 0.16};
  std::array<double, 2> e[3];
  for (int k = 0; k < 3; ++k) {
    e[k] = errors(amp[k]);
    std::printf("eps %.2f: velocity rel. error %.3e, force rel. error %.3e\n", amp[k], e[k][0], e[k][1]);
  }
  for (int k = 0; k < 2; ++k)
    for (int q = 0; q < 2; ++q) {
      const double order = std::log2(e[k + 1][q] / e[k][q]);
      std::printf("%s: order %.2f from eps %.2f to %.2f\n", q ? "force" : "velocity", order, amp[k],
                  amp[k + 1]);
      EXPECT_GT(order, 2.7) << (q ? "force" : "velocity") << " eps " << amp[k];
    }
  EXPECT_LT(e[0][0], 1e-4);
  EXPECT_LT(e[0][1], 1e-4);
}

// Centrifugal stiffening of a bent blade: the centrifugal generalized force of a hingeless blade bent in its
// own flap modes (slope varying from zero at the root), in vacuum, static, zero pitch. Its cubic part in the
// amplitude ε (odd part, by Richardson from ±ε, ±2ε) against the inextensible beam, u' = √(1 − w'²) − 1:
// dV/dε = ∫ N ε φ'² / √(1 − ε² φ'²), N(x) = ∫ₓᴸ m (e + ξ + u) dξ, whose ε³ coefficient is ∫ [½ T φ'⁴ + φ'²
// ΔN] dx with T = ∫ₓᴸ m (e + ξ) and ΔN = −½ ∫ₓᴸ m ∫₀^ξ φ'². The foreshortening's centrifugal force (ΔN)
// alone, or neither term, would be exact only for a uniform slope. Elastic forces (H–D, ½ EI w''²) are linear
// here and drop out of the cubic part.
TEST(KinematicsCentrifugal, BentBladeCubicTermMatchesInextensibleBeam) {
  auto c = test::uniform_case(5, 1.0, 0.0108, 0.0268, 0.00615, 1e4, 0.0132, 0.0247, 0.0);
  c.rotor.hub_offset = 0.05;
  c.aero = input::AeroInput{};
  c.aero->lock_number = 0.0;
  c.flight = input::FlightInput{0.0, std::nullopt};
  const pipeline::Analysis a = pipeline::run(c, {false, false});
  response::BladeModel model = response::make_blade_model(c, a.mesh, a.structure, a.sections, 12);
  constexpr int kGp = 8;  // exact for the products of the quadratic slopes below
  model.basis = response::make_modal_basis(a.mesh, a.structure.modes, model.basis.index, kGp);
  const auto& b = model.basis;
  const double e = model.rotor.hub_offset, L = b.blade_length;
  const auto& rule = gauss_legendre_01(kGp);
  for (const char* label : {"1F", "2F"}) {
    int k = 0;
    while (b.labels[k] != label) ++k;
    // φ' per element: the quadratic through its Gauss-point values (least squares, exact).
    const int ne = static_cast<int>(a.mesh.elements.size());
    std::vector<Eigen::Vector3d> coef(ne);
    for (int el = 0; el < ne; ++el) {
      Eigen::MatrixXd V(kGp, 3);
      Eigen::VectorXd y(kGp);
      for (int q = 0; q < kGp; ++q) {
        const double xi = rule.xi[q];
        V.row(q) << 1.0, xi, xi * xi;
        y[q] = b.B[el * kGp + q](response::kSdw, k);
      }
      coef[el] = V.colPivHouseholderQr().solve(y);
    }
    auto x0 = [&](int el) { return a.mesh.elements[el].x0; };
    auto len = [&](int el) { return a.mesh.elements[el].length(); };
    auto slope = [&](int el, double x) {
      const double xi = (x - x0(el)) / len(el);
      return coef[el][0] + coef[el][1] * xi + coef[el][2] * xi * xi;
    };
    auto integrate = [&](int el, double lo, double hi, const auto& f) {
      double s = 0.0;
      for (int q = 0; q < kGp; ++q) s += rule.weight[q] * f(el, lo + rule.xi[q] * (hi - lo));
      return s * (hi - lo);
    };
    auto elem_of = [&](double x) {
      int el = 0;
      while (el + 1 < ne && x > a.mesh.elements[el].x1) ++el;
      return el;
    };
    auto F = [&](double x) {  // ∫₀ˣ φ'²
      const int el = elem_of(x);
      double s = integrate(el, x0(el), x, [&](int j, double t) { return slope(j, t) * slope(j, t); });
      for (int j = 0; j < el; ++j)
        s += integrate(j, x0(j), x0(j) + len(j), [&](int i, double t) { return slope(i, t) * slope(i, t); });
      return s;
    };
    auto suffix = [&](double x, const auto& f) {  // ∫ₓᴸ m f, m = 1
      const int el = elem_of(x);
      double s = integrate(el, x, x0(el) + len(el), f);
      for (int j = el + 1; j < ne; ++j) s += integrate(j, x0(j), x0(j) + len(j), f);
      return s;
    };
    double cubic_T = 0.0, cubic_dN = 0.0;  // the ½ T φ'⁴ and φ'² ΔN parts
    for (int el = 0; el < ne; ++el) {
      cubic_T += integrate(el, x0(el), x0(el) + len(el), [&](int j, double x) {
        const double s2 = slope(j, x) * slope(j, x);
        return 0.5 * (e * (L - x) + 0.5 * (L * L - x * x)) * s2 * s2;
      });
      cubic_dN += integrate(el, x0(el), x0(el) + len(el), [&](int j, double x) {
        return -0.5 * suffix(x, [&](int, double t) { return F(t); }) * slope(j, x) * slope(j, x);
      });
    }
    const double cubic_exact = cubic_T + cubic_dN;
    // rotoropt: odd part of the modal residual of the mode.
    const Eigen::VectorXd zero = Eigen::VectorXd::Zero(b.modes);
    const Eigen::Matrix<double, response::kControls, 1> ctl =
        Eigen::Matrix<double, response::kControls, 1>::Zero();
    auto D = [&](double eps) {
      Eigen::VectorXd p = zero;
      p[k] = eps;
      const double rp = response::evaluate_blade(model, p, zero, zero, ctl, 0.0, false).r[k];
      const double rm = response::evaluate_blade(model, -p, zero, zero, ctl, 0.0, false).r[k];
      return 0.5 * (rp - rm);
    };
    const double eps = 0.02;
    const double cubic_code = (D(2 * eps) - 2 * D(eps)) / (6 * eps * eps * eps);
    std::printf(
        "%s: cubic coefficient rotoropt %.6e, inextensible beam %.6e (ratio %.5f); the T part "
        "%.4e or the foreshortening-centrifugal part %.4e alone would give %.3f or %.3f\n",
        label, cubic_code, cubic_exact, cubic_code / cubic_exact, cubic_T, cubic_dN, cubic_T / cubic_exact,
        cubic_dN / cubic_exact);
    EXPECT_NEAR(cubic_code / cubic_exact, 1.0, 0.01) << label;
  }
}
