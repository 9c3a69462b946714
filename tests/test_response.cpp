// Periodic response, trim and hub loads (docs/model.md §4-6) against closed forms, independent references,
// equilibrium and finite differences.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "reference/rigid_flap.hpp"
#include "rotoropt/core/errors.hpp"
#include "rotoropt/hubloads/hub_loads.hpp"
#include "rotoropt/input/case_input.hpp"
#include "rotoropt/pipeline/analysis.hpp"
#include "rotoropt/response/periodic_response.hpp"
#include "rotoropt/section/design.hpp"
#include "test_support.hpp"

using namespace rotoropt;

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

struct Solved {
  response::BladeModel model;
  response::PeriodicResponse r;
  hubloads::HubLoads hub;
};

response::BladeModel blade_model(const input::CaseInput& c) {
  const pipeline::Analysis a = pipeline::run(c, {false, false});
  return response::make_blade_model(c, a.mesh, a.structure, a.sections, c.analysis.modes);
}

Solved solve(const input::CaseInput& c) {
  pipeline::Analysis a = pipeline::run(c, {true, false});
  return {std::move(*a.blade), std::move(*a.response), *a.hub};
}

// The trim of two solutions agrees within a relative tolerance.
void expect_same_trim(const Solved& s, const Solved& base, double tol) {
  EXPECT_NEAR(s.r.trim.theta0 / base.r.trim.theta0, 1.0, tol);
  EXPECT_NEAR(s.r.trim.theta1s / base.r.trim.theta1s, 1.0, tol);
  EXPECT_NEAR(s.r.trim.alpha_s / base.r.trim.alpha_s, 1.0, tol);
  EXPECT_NEAR(s.r.trim.lambda / base.r.trim.lambda, 1.0, tol);
}

input::CaseInput shipped(const char* name) {
  return input::read_case(test::source_path(std::string("cases/") + name));
}

// Articulated, very stiff blade with zero hinge offset: a rigid flapping blade (ν = 1).
input::CaseInput rigid_blade(double mu) {
  auto c = test::uniform_case(5, 1.0, 100.0, 100.0, 100.0, 1e4, 0.005, 0.01, 0.0);
  c.rotor.root = input::RootType::articulated;
  c.rotor.lag_spring = 50.0;  // a stiff lag hinge (ν_L ≈ 12): flapping alone, as in the reference
  c.aero = input::AeroInput{};
  c.aero->cd0 = 0.0;
  c.flight = input::FlightInput{mu, std::nullopt};
  input::TrimInput t;
  t.type = input::TrimType::prescribed;
  t.theta0_deg = 8.0;
  t.theta1c_deg = 0.0;
  t.theta1s_deg = -4.0;
  t.shaft_tilt_deg = 0.0;
  t.inflow_ratio = 0.04;
  c.trim = t;
  return c;
}

}  // namespace

// Rigid flapping, β'' + β = γ ∫ x ½ (θ u_T − u_P¾) Ū dx (Ū = u_T, or |u_T| with the "sign" reverse
// flow), solved independently by shooting on the periodic-coefficient ODE
// (tests/reference/rigid_flap.hpp): β0, β1c, β1s and C_T/σ within 3 %.
TEST(Response, RigidBladeReproducesRigidFlappingSolution) {
  for (auto [mu, model] :
       {std::pair{0.0, input::ReverseFlowModel::linear}, std::pair{0.3, input::ReverseFlowModel::linear},
        std::pair{0.3, input::ReverseFlowModel::sign}}) {
    auto c = rigid_blade(mu);
    c.aero->reverse_flow = model;
    const Solved s = solve(c);
    rotoropt_ref::AeroOptions opt;
    opt.reverse_flow_abs = model == input::ReverseFlowModel::sign;
    opt.chord = c.aero->chord;
    const auto ref = rotoropt_ref::rigid_flap_periodic_numeric(5.5, 1.0, mu, 0.04, 8 * kDeg, 0.0, -4 * kDeg,
                                                               0.07, c.aero->cl_alpha, 4000, opt);
    const Eigen::MatrixXd tip = hubloads::tip_response(s.model, s.r, 3);
    const double L = 1.0;
    EXPECT_NEAR(tip(0, 0) / L / ref.beta0, 1.0, 0.03) << "beta0, mu " << mu;
    EXPECT_NEAR(s.r.CT_over_sigma / ref.CT_over_sigma, 1.0, 0.03) << "CT/sigma, mu " << mu;
    if (mu > 0) {
      EXPECT_NEAR(tip(0, 1) / L / ref.beta1c, 1.0, 0.03) << "beta1c";
      EXPECT_NEAR(tip(0, 2) / L / ref.beta1s, 1.0, 0.03) << "beta1s";
    }
    std::printf("mu %.1f: beta0 %.5f (ref %.5f) beta1c %.5f (%.5f) beta1s %.5f (%.5f) CT/s %.5f (%.5f)\n", mu,
                tip(0, 0), ref.beta0, tip(0, 1), ref.beta1c, tip(0, 2), ref.beta1s, s.r.CT_over_sigma,
                ref.CT_over_sigma);
  }
}

// Propulsive trim: the mean hub loads balance weight and fuselage drag, and the moments about the
// c.g. vanish, written here independently of the solver.
TEST(Response, TrimmedShippedCasesBalanceTheVehicle) {
  for (const char* name : {"generic.toml", "boxbeam.toml"}) {
    const auto c = shipped(name);
    const Solved s = solve(c);
    const double a = c.aero->cl_alpha, gamma = c.aero->lock_number, sigma = c.aero->solidity,
                 mu = c.flight->advance_ratio;
    const double Fc = gamma * c.rotor.blades / (3 * a);  // force of C/σ = 1
    const double W = c.trim->CW_over_sigma * Fc;
    const double as = s.r.trim.alpha_s, ps = s.r.trim.phi_s, h = c.trim->cg_below_hub;
    const auto& F = s.hub.mean;
    // Thrust tilted forward by α_s and to starboard by φ_s: level-frame components.
    const Eigen::Matrix3d Rx = Eigen::AngleAxisd(-ps, Eigen::Vector3d::UnitX()).toRotationMatrix();
    const Eigen::Matrix3d Ry = Eigen::AngleAxisd(-as, Eigen::Vector3d::UnitY()).toRotationMatrix();
    const Eigen::Vector3d Fl = Ry * Rx * F.head<3>();
    const double drag = Fc / sigma * 0.5 * c.trim->fuselage_drag * std::pow(mu / std::cos(as), 2);
    const double tol = 1e-6;
    EXPECT_NEAR((Fl[0] + drag) / W, 0.0, tol) << name;
    EXPECT_NEAR(Fl[1] / W, 0.0, tol) << name;
    EXPECT_NEAR((Fl[2] - W) / W, 0.0, tol) << name;
    EXPECT_NEAR((F[3] - h * F[1]) / W, 0.0, tol) << name;
    EXPECT_NEAR((F[4] + h * F[0]) / W, 0.0, tol) << name;
    const double lam = s.r.trim.lambda, CT = sigma * F[2] / Fc;
    EXPECT_NEAR(lam, mu * std::tan(as) + CT / (2 * std::sqrt(mu * mu + lam * lam)), tol) << name;
    EXPECT_GT(as, 0.0) << "the rotor must tilt forward to overcome the fuselage drag";
    EXPECT_LT(F[5], 0.0) << "rotor torque on the hub opposes the counter-clockwise rotation";
  }
}

// Summing N_b identical blades leaves only multiples of N_b/rev; the sampled explicit blade sum
// and the exact quadrature of one blade's fixed-frame loads give the same 4/rev.
TEST(HubLoads, OnlyMultiplesOfFourPerRevSurviveAndAgreeWithQuadrature) {
  const auto c = shipped("boxbeam.toml");
  const Solved s = solve(c);
  const Eigen::MatrixXd H = hubloads::hub_load_history(s.model, s.r, 288);
  for (int k = 0; k < 6; ++k) {
    const Eigen::VectorXd hk = hubloads::harmonics(H.col(k), 12);
    const double scale = std::hypot(hk[7], hk[8]);
    for (int q = 1; q <= 12; ++q) {
      const double amp = std::hypot(hk[2 * q - 1], hk[2 * q]);
      if (q % 4 != 0) {
        EXPECT_LT(amp, 1e-9 * (scale + 1e-3)) << "component " << k << " harmonic " << q;
      }
    }
    EXPECT_NEAR(scale / s.hub.amplitude_Nb[k], 1.0, 0.01) << "component " << k;
    EXPECT_NEAR(hk[0], s.hub.mean[k], 1e-4 * std::abs(s.hub.mean[2])) << "mean " << k;
  }
}

// The trim, the tip response, the mean forces, J and every 4/rev hub load of two solutions agree
// within `tol` (relative; the tip response and mean forces relative to their largest entry).
void expect_converged(const Solved& s, const Solved& base, double tol, double load_tol) {
  expect_same_trim(s, base, tol);
  for (int k = 0; k < 3; ++k)
    EXPECT_NEAR(s.hub.mean[k] / base.hub.mean[2], base.hub.mean[k] / base.hub.mean[2], tol) << "mean " << k;
  const Eigen::MatrixXd t0 = hubloads::tip_response(base.model, base.r, 5),
                        t1 = hubloads::tip_response(s.model, s.r, 5);
  EXPECT_LT((t1 - t0).cwiseAbs().maxCoeff(), tol * t0.cwiseAbs().maxCoeff());
  EXPECT_NEAR(s.hub.objective / base.hub.objective, 1.0, load_tol);
  for (int k = 0; k < 6; ++k)
    EXPECT_NEAR(s.hub.amplitude_Nb[k] / base.hub.amplitude_Nb[k], 1.0, load_tol) << "4/rev " << k;
}

// Discretization in time: 6 → 12 time elements change trim, tip response and every 4/rev hub load
// by < 1 % (with the default quintic elements; docs/model.md for why not quartic).
TEST(Response, ConvergedInTimeElements) {
  for (const char* name : {"boxbeam.toml", "generic.toml"}) {
    SCOPED_TRACE(name);
    const auto c = shipped(name);
    const Solved base = solve(c);
    auto fine = c;
    fine.analysis.time_elements = 12;
    expect_converged(solve(fine), base, 0.01, 0.01);
  }
}

// Modal truncation: from the default 12 modes (3L, 3F, 3T, 3A) to 16 everything changes by < 1 %
// (measured: 4/rev loads ≤ 0.91 %, trim ≤ 0.02 %).
TEST(Response, ConvergedInModes) {
  for (const char* name : {"boxbeam.toml", "generic.toml"}) {
    SCOPED_TRACE(name);
    const auto c = shipped(name);
    ASSERT_EQ(c.analysis.modes, 12);
    const Solved base = solve(c);
    auto more = c;
    more.analysis.modes = 16;
    expect_converged(solve(more), base, 0.01, 0.01);
  }
}

// The paper's 8-mode basis (2 of each family): trim and tip response are within 1 % of 12 modes,
// but the 4/rev hub loads are not (measured up to 3.0 %, F_Z: the third flap, lag and torsion
// modes together; docs/model.md). This is why the default is 12. Bounded at 3.5 % so a change shows.
TEST(Response, PaperModalBasisTruncation) {
  const auto c = shipped("boxbeam.toml");
  const Solved base = solve(c);
  auto paper = c;
  paper.analysis.modes = 8;
  const Solved s = solve(paper);
  expect_converged(s, base, 0.01, 0.035);
  double worst = 0.0;
  for (int k = 0; k < 6; ++k)
    worst = std::max(worst, std::abs(s.hub.amplitude_Nb[k] / base.hub.amplitude_Nb[k] - 1));
  // A tripwire, not a reference check: if the 8-mode basis ever converges to 1 %, the reason for the
  // default of 12 is gone; revisit it in docs/model.md.
  EXPECT_GT(worst, 0.01);
}

// The modified Newton iteration from a poor start (zero controls and shaft tilt) has to refresh its
// tangent (the in-place refactorization path) and reaches the same trimmed solution.
TEST(Response, PoorStartRefreshesTangentAndReachesTheSameTrim) {
  const auto c = shipped("boxbeam.toml");
  const Solved base = solve(c);
  EXPECT_EQ(base.r.tangent_factorizations, 1);
  auto poor = c;
  poor.trim->theta0_deg = poor.trim->theta1s_deg = poor.trim->shaft_tilt_deg = 0.0;
  const Solved s = solve(poor);
  EXPECT_GE(s.r.tangent_factorizations, 2);
  expect_same_trim(s, base, 1e-6);
  for (int k = 0; k < 6; ++k)
    EXPECT_NEAR(s.hub.amplitude_Nb[k] / base.hub.amplitude_Nb[k], 1.0, 1e-5) << "4/rev " << k;
}

// Lim & Chopra, Table 6, baseline box-beam blade: 4/rev hub loads ×10⁻³ (F_X, F_Y, F_Z, M_X, M_Y,
// M_Z). The paper gives neither μ nor the inflow model; with μ = 0.3 and uniform inflow (docs/model.md §3)
// ours are within 8.2 % of each (measured 0.792 0.778 0.340 0.330 0.335 0.177), asserted within 15 %
// (the "sign" reverse-flow model, F_Z 0.74, would fail).
TEST(Response, BoxBeamBaselineNearTable6) {
  const double table6[6] = {0.792, 0.724, 0.343, 0.337, 0.335, 0.193};
  const Solved s = solve(shipped("boxbeam.toml"));
  for (int k = 0; k < 6; ++k)
    EXPECT_NEAR(s.hub.amplitude_Nb[k] * 1e3 / table6[k], 1.0, 0.15) << "4/rev " << k;
}

// The coupled tangent K_t (response + trim) against central differences of the coupled residual.
TEST(Response, CoupledTangentMatchesCentralDifferences) {
  auto c = shipped("generic.toml");
  c.analysis.modes = 5;
  c.aero->inflow = input::InflowModel::drees;
  const auto model = blade_model(c);
  const auto vehicle = response::make_vehicle_model(c);
  response::TimeMesh time;
  time.elements = 2;
  time.order = 3;
  time.gauss = 5;
  const int nx = model.basis.modes * time.nodes(), n = nx + 6;
  Eigen::VectorXd z(n);
  for (int i = 0; i < nx; ++i) z[i] = 1e-3 * std::sin(0.7 * i + 0.3);
  z.tail(6) << 0.15, 0.02, -0.08, 0.09, 0.01, 0.04;
  const auto trim0 = response::initial_trim(c);
  const auto sys = response::coupled_system(model, vehicle, time, z, trim0, true);
  for (int j = 0; j < n; ++j) {
    const double h = 1e-6;
    Eigen::VectorXd zp = z, zm = z;
    zp[j] += h, zm[j] -= h;
    const Eigen::VectorXd fd = (response::coupled_system(model, vehicle, time, zp, trim0, false).residual -
                                response::coupled_system(model, vehicle, time, zm, trim0, false).residual) /
                               (2 * h);
    EXPECT_LT((sys.jacobian.col(j) - fd).cwiseAbs().maxCoeff(),
              1e-6 * std::max(1.0, fd.cwiseAbs().maxCoeff()))
        << "column " << j;
  }
}

// A response that cannot converge in the allowed iterations says which residual failed.
TEST(Response, NonConvergenceNamesTheResidual) {
  auto c = shipped("generic.toml");
  c.analysis.max_iterations = 1;
  try {
    solve(c);
    FAIL() << "expected ConvergenceError";
  } catch (const ConvergenceError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("did not converge"), std::string::npos) << msg;
    EXPECT_NE(msg.find("residual"), std::string::npos) << msg;
  }
}

// Eq. (9) in closed form: a radial (outward) root force at ψ = 90° points to starboard (+Y_H), a
// lead-direction force there points forward (−X_H); at ψ = 0 the blade is over the tail.
TEST(HubLoads, RotatingToFixedFrameDirections) {
  response::Vector6 radial = response::Vector6::Zero(), lead = radial;
  radial[0] = 1.0, lead[1] = 1.0;
  const double q = std::numbers::pi / 2;
  EXPECT_NEAR(response::to_hub_frame(radial, 0.0)[0], 1.0, 1e-15);  // outward over the tail = aft
  EXPECT_NEAR(response::to_hub_frame(radial, q)[1], 1.0, 1e-15);
  EXPECT_NEAR(response::to_hub_frame(lead, q)[0], -1.0, 1e-15);
  EXPECT_NEAR(response::to_hub_frame(lead, 0.0)[1], 1.0, 1e-15);  // counter-clockwise rotation
  response::Vector6 m = response::Vector6::Zero();
  m[3] = 1.0;  // a moment about the blade axis, with the blade at ψ = 90°, is about +Y_H (pitch)
  EXPECT_NEAR(response::to_hub_frame(m, q)[4], 1.0, 1e-15);
}

// Power balance, independent of the solver's equations: the shaft torque (−M_Z, the hub yaw
// moment) equals induced + profile + parasite power, C_Q/σ ≈ (C_T/σ) λ_i + (c_d0/8)(1 + 4.65 μ²)
// + (f/πR²) μ_V³ / (2σ) (Johnson, Helicopter Theory, §5), within the estimate's accuracy.
TEST(Response, RotorTorqueMatchesPowerEstimate) {
  for (const char* name : {"generic.toml", "boxbeam.toml"}) {
    const auto c = shipped(name);
    const Solved s = solve(c);
    const double a = c.aero->cl_alpha, gamma = c.aero->lock_number, sigma = c.aero->solidity,
                 mu = c.flight->advance_ratio;
    const double CQ_sigma = -s.hub.mean[5] * 3 * a / (gamma * c.rotor.blades);
    const double CT = s.r.CT_over_sigma * sigma, lam = s.r.trim.lambda;
    const double lambda_i = CT / (2 * std::sqrt(mu * mu + lam * lam));
    const double muV = mu / std::cos(s.r.trim.alpha_s);
    const double estimate = s.r.CT_over_sigma * lambda_i + c.aero->cd0 / 8 * (1 + 4.65 * mu * mu) +
                            c.trim->fuselage_drag * std::pow(muV, 3) / (2 * sigma);
    EXPECT_NEAR(CQ_sigma / estimate, 1.0, 0.05)
        << name << ": C_Q/sigma " << CQ_sigma << " estimate " << estimate;
  }
}
