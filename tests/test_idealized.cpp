// [analysis] plausibility = "idealized" (docs/input.md, "Plausibility"): a case FILE admits the
// near-rigid articulated blade of verification studies, whose rotating flap and lag frequencies and
// hover flap root then reproduce the closed forms of a rigid articulated blade; the default ranges
// still refuse it.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <functional>
#include <string>

#include "cli_runner.hpp"
#include "rotoropt/core/errors.hpp"
#include "rotoropt/input/case_input.hpp"
#include "rotoropt/input/plausibility.hpp"
#include "rotoropt/pipeline/analysis.hpp"

using namespace rotoropt;

namespace {

constexpr const char* kFile = "near_rigid.toml";

// A near-rigid articulated blade: uniform m = 1 from the hinge at e to the tip, EI_y = EI_z = GJ =
// 100 (10⁴ times a real blade's), flap and lag hinge springs, in hover at zero pitch and inflow.
constexpr double kE = 0.05, kFlapSpring = 0.2, kLagSpring = 50.0, kEI = 100.0, kGamma = 5.5;
const std::string kNearRigid = R"(
[rotor]
blades = 4
hub_offset = 0.05
root = "articulated"
flap_spring = 0.2
lag_spring = 50

[blade]
elements = 5

[blade.properties]
mass = 1.0
EIy = 100
EIz = 100
GJ = 100
EA = 1e4
km1 = 0.005
km2 = 0.01

[aero]
lock_number = 5.5
solidity = 0.07
chord = 0.055

[flight]
advance_ratio = 0.0

[trim]
type = "prescribed"
theta0_deg = 0.0
inflow_ratio = 0.0

[analysis]
modes = 8
stability_modes = 6
)";

std::string replace(std::string s, const std::string& from, const std::string& to) {
  const auto at = s.find(from);
  if (at == std::string::npos) throw std::logic_error("replace: '" + from + "' not in the case");
  return s.replace(at, from.size(), to);
}

std::string idealized(const std::string& text) {
  return replace(text, "[analysis]\n", "[analysis]\nplausibility = \"idealized\"\n");
}

// The InputError message of parsing `text`, or "" if it parses.
std::string error_of(const std::string& text) {
  try {
    (void)input::parse_case(text, kFile);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

// The lowest root β L > 0 of the non-rotating uniform beam (m, EI, length L) pinned at the root with a
// rotational spring K (EI w''(0) = K w'(0)) and free at the tip, from w = A sin βx + B (cos βx −
// cosh βx) + C sinh βx: rows [A, C, B] of the root-moment and the two tip conditions,
//   [K, K, 2 EI β], [−sin βL, sinh βL, −(cos βL + cosh βL)], [−cos βL, cosh βL, sin βL − sinh βL].
// ω² = EI β⁴ / m. K → ∞ gives the cantilever (1 + cos cosh = 0), K = 0 the pinned-free beam.
double spring_beam_omega2(double K, double EI, double L) {
  const auto det = [&](double b) {
    const double x = b * L, s = std::sin(x), c = std::cos(x), sh = std::sinh(x), ch = std::cosh(x);
    const double a11 = K, a12 = K, a13 = 2.0 * EI * b;
    const double a21 = -s, a22 = sh, a23 = -(c + ch);
    const double a31 = -c, a32 = ch, a33 = s - sh;
    return a11 * (a22 * a33 - a23 * a32) - a12 * (a21 * a33 - a23 * a31) + a13 * (a21 * a32 - a22 * a31);
  };
  // Scan up from small βL for the first sign change (the rigid-spring root lies below the cantilever's
  // 1.875), then bisect: bounded, NaN-safe.
  const double step = 1e-3 / L;
  double lo = step, flo = det(lo);
  for (int i = 0; i < 5000 && std::isfinite(flo); ++i) {
    const double hi = lo + step, fhi = det(hi);
    if ((flo < 0.0) != (fhi < 0.0)) {
      double a = lo, b = hi;
      for (int k = 0; k < 100; ++k) {
        const double m = 0.5 * (a + b);
        if ((det(a) < 0.0) != (det(m) < 0.0))
          b = m;
        else
          a = m;
      }
      const double beta = 0.5 * (a + b);
      return EI * beta * beta * beta * beta;
    }
    lo = hi, flo = fhi;
  }
  return std::nan("");
}

}  // namespace

// The default ranges catch unit mistakes, so they refuse the near-rigid blade, key by key.
TEST(Idealized, DefaultRangesRefuseTheNearRigidBlade) {
  EXPECT_EQ(error_of(kNearRigid), "near_rigid.toml:7: rotor.lag_spring: must be in [0, 10] (got 50)");
  EXPECT_EQ(error_of(replace(kNearRigid, "lag_spring = 50", "lag_spring = 5")),
            "near_rigid.toml:14: blade.properties.EIy: must be in [1e-05, 1] (got 100)");
  // The classic rotating-beam table's EI_z = 3, on an otherwise real blade.
  const std::string beam_table = replace(
      replace(replace(replace(kNearRigid, "lag_spring = 50", "lag_spring = 5"), "EIy = 100", "EIy = 0.5"),
              "EIz = 100", "EIz = 3"),
      "GJ = 100", "GJ = 0.5");
  EXPECT_EQ(error_of(beam_table), "near_rigid.toml:15: blade.properties.EIz: must be in [1e-05, 1] (got 3)");
  EXPECT_EQ(error_of(idealized(beam_table)), "");
  EXPECT_EQ(error_of(idealized(kNearRigid)), "");
  // "real" is the default, written out.
  EXPECT_EQ(error_of(replace(kNearRigid, "[analysis]\n", "[analysis]\nplausibility = \"real\"\n")),
            error_of(kNearRigid));
}

TEST(Idealized, UnknownSettingIsBadInputNamingTheKey) {
  const std::string british =
      replace(kNearRigid, "[analysis]\n", "[analysis]\nplausibility = \"idealised\"\n");
  // Reported before the ranges it would set (EIy = 100 is only wrong if the setting is "real").
  EXPECT_EQ(error_of(british),
            "near_rigid.toml:35: analysis.plausibility: must be one of \"real\", \"idealized\" (got "
            "\"idealised\")");
  EXPECT_EQ(error_of(replace(kNearRigid, "[analysis]\n", "[analysis]\nplausibility = true\n")),
            "near_rigid.toml:35: analysis.plausibility: expected a string, got a boolean");
}

// Only the bending, torsion and hinge ranges widen, to 1e3; the rest stay as they are.
TEST(Idealized, WidensOnlyTheStiffnessAndHingeRanges) {
  const std::string base = idealized(kNearRigid);
  for (const char* key : {"EIy = 100", "EIz = 100", "GJ = 100"}) {
    const std::string k = std::string(key).substr(0, std::string(key).find(' '));
    EXPECT_EQ(error_of(replace(base, key, k + " = 1000")), "") << k;
    EXPECT_NE(error_of(replace(base, key, k + " = 1001"))
                  .find("blade.properties." + k + ": must be in [1e-05, 1000] (got 1001)"),
              std::string::npos)
        << k;
  }
  EXPECT_EQ(error_of(replace(replace(base, "flap_spring = 0.2", "flap_spring = 1000"), "lag_spring = 50",
                             "lag_spring = 1000\nlag_damper = 1000")),
            "");
  EXPECT_NE(error_of(replace(base, "lag_spring = 50", "lag_spring = 1000.5"))
                .find("rotor.lag_spring: must be in [0, 1000] (got 1000.5)"),
            std::string::npos);
  EXPECT_NE(error_of(replace(base, "lag_spring = 50", "lag_spring = 50\nlag_damper = 2000"))
                .find("rotor.lag_damper: must be in [0, 1000] (got 2000)"),
            std::string::npos);
  // Unchanged: mass, EA, hub offset, the design scales' own range, hinge keys on a hingeless root.
  EXPECT_NE(error_of(replace(base, "mass = 1.0", "mass = 200")).find("must be in [0.01, 100]"),
            std::string::npos);
  EXPECT_NE(error_of(replace(base, "EA = 1e4", "EA = 1e8")).find("must be in [1, 10000000]"),
            std::string::npos);
  EXPECT_NE(error_of(replace(base, "hub_offset = 0.05", "hub_offset = 0.3")).find("must be in [0, 0.25]"),
            std::string::npos);
  EXPECT_NE(
      error_of(replace(base, "[aero]", "[design]\nEIy_scale = 25\n\n[aero]")).find("must be in [0.05, 20]"),
      std::string::npos);
  EXPECT_NE(error_of(replace(base, "root = \"articulated\"", "root = \"hingeless\""))
                .find("rotor.flap_spring: only allowed with root = \"articulated\""),
            std::string::npos);
  // The product with a design scale is checked against the widened range.
  EXPECT_EQ(error_of(replace(base, "[aero]", "[design]\nEIy_scale = 10\n\n[aero]")), "");
  EXPECT_NE(error_of(replace(base, "[aero]", "[design]\nEIy_scale = 20\n\n[aero]"))
                .find("design.EIy_scale: element 0: the flap stiffness EIy of the design is 2000, outside "
                      "[1e-05, 1000]"),
            std::string::npos);
}

TEST(Idealized, OutputSaysSoInOneLine) {
  const std::string soft =
      replace(replace(replace(replace(kNearRigid, "EIy = 100", "EIy = 0.5"), "EIz = 100", "EIz = 0.5"),
                      "GJ = 100", "GJ = 0.5"),
              "lag_spring = 50", "lag_spring = 5");
  const input::CaseInput real = input::parse_case(soft, kFile);
  EXPECT_EQ(real.analysis.plausibility, input::Plausibility::real);
  EXPECT_FALSE(input::plausibility_notice(real).has_value());
  const input::CaseInput c = input::parse_case(idealized(kNearRigid), kFile);
  EXPECT_EQ(c.analysis.plausibility, input::Plausibility::idealized);
  const auto notice = input::plausibility_notice(c);
  ASSERT_TRUE(notice.has_value());
  EXPECT_EQ(*notice, "plausibility: idealized (stiffness and hinge ranges widened to 1e3; docs/input.md)");
  EXPECT_EQ(notice->find('\n'), std::string::npos);
}

// The rigid articulated blade: uniform m = 1 over ξ = r − e in [0, L], L = 1 − e, hinges at r = e,
// no precone. About the hinge I_b = ∫ m ξ² dξ = L³/3, S_b = ∫ m ξ dξ = L²/2. The centrifugal force
// m (e + ξ) Ω² on the flapped blade gives the restoring moment (I_b + e S_b) β, on the lagged blade
// e S_b ζ (the force points away from the shaft, not the hinge), and the hinge springs K β, K ζ
// act on the root slopes, so
//   ν_β² = 1 + e S_b / I_b + K_β / I_b = 1 + (3/2) e/(1 − e) + 3 K_β/(1 − e)³,
//   ν_ζ² =     e S_b / I_b + K_ζ / I_b =     (3/2) e/(1 − e) + 3 K_ζ/(1 − e)³.
// The elastic correction, from the series flexibility of the hinge spring and the beam (Dunkerley):
// the spring part ω_K² = K / I_b of ν² is lowered by the fraction ω_K² / ω_B², ω_B² = 12.36 EI/(m L⁴)
// the first bending frequency of the blade clamped at the hinge (1517 here): flap 0.7 / 1517 = 5e-4;
// lag 175 / 1517 = 10 %. So the flap frequency matches the rigid closed form within 2e-3 (also the
// section's rotary inertia, (k_m/L)² ≈ 1e-4), and the lag frequency lies between the Dunkerley estimate
// and the rigid value, which is also a Rayleigh upper bound (the rigid shape is a trial function of
// the elements); an exact reference for the lag, the lowest root of the spring-hinged uniform beam
// (spring_beam_omega2) plus the centrifugal e S_b / I_b, matches within 0.5 %.
TEST(Idealized, NearRigidArticulatedBladeReproducesRigidClosedForms) {
  const input::CaseInput c = input::parse_case(idealized(kNearRigid), kFile);
  const pipeline::Analysis a = pipeline::run(c);
  const structure::RotatingModes& modes = a.structure.modes;
  const int flap = modes.find("1F"), lag = modes.find("1L");
  ASSERT_GE(flap, 0);
  ASSERT_GE(lag, 0);
  const double L = 1.0 - kE, Ib = L * L * L / 3.0, Sb = L * L / 2.0;
  const double nu_b2 = 1.0 + kE * Sb / Ib + kFlapSpring / Ib;
  const double nu_z2 = kE * Sb / Ib + kLagSpring / Ib;
  EXPECT_NEAR(nu_b2, 1.0 + 1.5 * kE / (1.0 - kE) + 3.0 * kFlapSpring / (L * L * L), 1e-14);
  const double flap2 = modes.omega2[flap], lag2 = modes.omega2[lag];
  EXPECT_NEAR(flap2 / nu_b2, 1.0, 2e-3) << "1F " << std::sqrt(flap2) << " vs rigid " << std::sqrt(nu_b2);
  const double omega_B2 = 12.362 * kEI / (L * L * L * L);
  const double dunkerley = 1.0 / (1.0 / (kLagSpring / Ib) + 1.0 / omega_B2) + kE * Sb / Ib;
  EXPECT_LE(lag2, nu_z2 * (1.0 + 1e-3)) << "1L " << std::sqrt(lag2);
  EXPECT_GE(lag2, dunkerley * (1.0 - 5e-3)) << "1L " << std::sqrt(lag2);
  const double exact = spring_beam_omega2(kLagSpring, kEI, L) + kE * Sb / Ib;
  EXPECT_NEAR(lag2 / exact, 1.0, 5e-3) << "1L " << std::sqrt(lag2) << " vs spring-beam " << std::sqrt(exact);
  std::printf("1F %.5f (rigid %.5f), 1L %.4f (rigid %.4f, Dunkerley %.4f, spring-beam %.4f) /rev\n",
              std::sqrt(flap2), std::sqrt(nu_b2), std::sqrt(lag2), std::sqrt(nu_z2), std::sqrt(dunkerley),
              std::sqrt(exact));

  // Hover at zero pitch and inflow: the lift of the flapping blade, (γ/6)(−u_P u_T) per length with
  // u_T = r, u_P = ξ β' (γ defined with I0 = m0 R³/3, docs/model.md §1), has the moment
  // −(γ/6) ∫ r ξ² dξ β' = −(γ/6)(L⁴/4 + e L³/3) β' about the hinge, so β'' + (γ/8)(1 + e/3) β' + ν_β² β = 0
  // and the flap root is −(γ/16)(1 + e/3) ± i √(ν_β² − (γ(1 + e/3)/16)²) (e = 0: the −γ/16 of
  // tests/test_stability.cpp).
  ASSERT_TRUE(a.stability.has_value());
  const auto* root = a.stability->find("1F");
  ASSERT_NE(root, nullptr);
  const double re = -kGamma / 16.0 * (1.0 + kE / 3.0), im = std::sqrt(flap2 - re * re);
  EXPECT_NEAR(root->real / re, 1.0, 5e-3) << root->real;
  EXPECT_NEAR(root->imag / im, 1.0, 5e-3) << root->imag;
}

// The exact reference itself: its limits are the pinned-free rigid rotation (small K: ω² = 3K/L³) and
// the cantilever (large K: βL = 1.8751).
TEST(Idealized, SpringHingedBeamReferenceLimits) {
  EXPECT_NEAR(spring_beam_omega2(1e-3, 100.0, 1.0) / 3e-3, 1.0, 1e-4);
  EXPECT_NEAR(spring_beam_omega2(1e9, 1.0, 1.0), std::pow(1.8751040687, 4), 1e-3);
}

// The program prints the notice once, on stderr (stdout stays the result, e.g. JSON).
TEST(Idealized, ProgramPrintsTheNoticeOnStderr) {
  const std::string dir = ::testing::TempDir();
  const std::string path = dir + "/near_rigid_cli.toml";
  {
    std::FILE* f = std::fopen(path.c_str(), "w");
    ASSERT_NE(f, nullptr);
    const std::string text = idealized(kNearRigid);
    std::fwrite(text.data(), 1, text.size(), f);
    std::fclose(f);
  }
  const test::CliProcess r = test::run_cli("modes " + path + " --json -", path + ".err");
  EXPECT_EQ(r.status, 0);
  const std::string& out = r.out;
  const std::string& stderr_text = r.err;
  const input::CaseInput c = input::parse_case(idealized(kNearRigid), kFile);
  EXPECT_EQ(stderr_text, *input::plausibility_notice(c) + "\n");
  ASSERT_FALSE(out.empty());
  EXPECT_EQ(out.front(), '{');  // the JSON alone on stdout
}
