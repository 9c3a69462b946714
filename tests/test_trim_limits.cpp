// Physical trims only (docs/model.md, "Trim limits"): a converged trim is accepted only with its
// controls, tilts and inflow ratio within their input ranges, its tilts wrapped into (−180, 180] deg;
// outside them the analysis ends with the ConvergenceError (exit 3) naming the unknown, the excess and
// the limit. A trim whose mean lift coefficient 6 C_T/σ exceeds aero.stall_lift_coefficient warns.
// The blade: tests/cases/softinplane-cw015.toml (the soft-inplane hingeless blade of
// softinplane-opt.toml at C_W/σ 0.15).
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numbers>
#include <regex>
#include <string>

#include "cli_runner.hpp"
#include "reference/trim_equilibrium.hpp"
#include "rotoropt/core/errors.hpp"
#include "rotoropt/input/case_input.hpp"
#include "rotoropt/pipeline/analysis.hpp"
#include "rotoropt/response/trim_limits.hpp"
#include "rotoropt/section/design_space.hpp"
#include "rotoropt/sensitivity/design_point.hpp"
#include "test_support.hpp"

using namespace rotoropt;

namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kDeg = kPi / 180.0;
constexpr double kCW = 0.15;  // the case's C_W/σ

input::CaseInput high_loading(double mu) {
  auto c = input::read_case(test::source_path("tests/cases/softinplane-cw015.toml"));
  c.flight->advance_ratio = mu;
  return c;
}

// The start a user may give within the input's ranges that Newton takes to the upper branch.
input::CaseInput far_start(double mu) {
  auto c = high_loading(mu);
  c.trim->theta0_deg = 40.0;
  c.trim->shaft_tilt_deg = 30.0;
  c.trim->inflow_ratio = 0.5;
  return c;
}

// The limits, written here from docs/model.md ("Trim limits"), on an accepted trim.
void expect_within_limits(const response::TrimVariables& t, double mu) {
  EXPECT_GE(t.theta0, -20 * kDeg) << mu;
  EXPECT_LE(t.theta0, 40 * kDeg) << mu;
  for (double v : {t.theta1c, t.theta1s, t.alpha_s, t.phi_s}) {
    EXPECT_GE(v, -30 * kDeg) << mu;
    EXPECT_LE(v, 30 * kDeg) << mu;
  }
  EXPECT_GE(t.lambda, -0.5) << mu;
  EXPECT_LE(t.lambda, 0.5) << mu;
}

// The failure of an out-of-limit trim: one line naming the unknown, its value, the range, the excess
// and the advance ratio.
const std::regex kLimitLine(
    "trim: [a-z ]+ (theta_0|theta_1c|theta_1s|alpha_s|phi_s|lambda) = -?[0-9.]+( deg)? left its range "
    "\\[-?[0-9.]+, -?[0-9.]+\\]( deg)? by [0-9.e+-]+( deg)? at advance_ratio [0-9.]+");

using CliRun = test::CliProcess;

std::filesystem::path scratch() {
  return test::test_scratch("rotoropt_trim_limits_");
}

// `rotoropt analyze --no-stability --json -` of the case file with `edits` (key = value lines) put at
// the top of the tables they name, e.g. {"[flight]", "advance_ratio = 0.48"}.
CliRun analyze(const std::vector<std::pair<std::string, std::string>>& edits) {
  std::ifstream in(test::source_path("tests/cases/softinplane-cw015.toml"));
  std::string text(std::istreambuf_iterator<char>(in), {});
  for (const auto& [table, line] : edits) {
    const std::string key = line.substr(0, line.find(' '));
    // Replace the key if the case has it, else add it under its table.
    const std::regex has("\n" + key + " = [^\n]*");
    if (std::regex_search(text, has))
      text = std::regex_replace(text, has, "\n" + line);
    else
      text.replace(text.find(table + "\n"), table.size() + 1, table + "\n" + line + "\n");
  }
  const auto dir = scratch();
  const auto path = dir / "case.toml";
  std::ofstream(path) << text;
  return test::run_cli("analyze " + path.string() + " --no-stability --json -", dir / "stderr");
}

}  // namespace

// Closed forms: (−180, 180] deg, the user's −1439.4 and 360.5 deg among them.
TEST(TrimLimits, AnglesWrapIntoTheHalfOpenInterval) {
  EXPECT_DOUBLE_EQ(response::wrap_angle(kPi), kPi);
  EXPECT_DOUBLE_EQ(response::wrap_angle(-kPi), kPi);
  EXPECT_DOUBLE_EQ(response::wrap_angle(3 * kPi), kPi);
  EXPECT_NEAR(response::wrap_angle(-1439.4 * kDeg), 0.6 * kDeg, 1e-12);
  EXPECT_NEAR(response::wrap_angle(360.5 * kDeg), 0.5 * kDeg, 1e-12);
  EXPECT_NEAR(response::wrap_angle(-30 * kDeg), -30 * kDeg, 1e-15);
  response::TrimVariables t;
  t.alpha_s = 2 * kPi + 0.1, t.phi_s = -1439.4 * kDeg;
  response::wrap_tilts(t);
  EXPECT_NEAR(t.alpha_s, 0.1, 1e-12);
  EXPECT_NEAR(t.phi_s, 0.6 * kDeg, 1e-12);
}

// The line names the unknown, the excess and the limit; a wind-tunnel trim does not solve for the tilts,
// so they are not its limits.
TEST(TrimLimits, ViolationNamesTheUnknownTheExcessAndTheLimit) {
  response::TrimVariables t;
  t.theta0 = 62.9 * kDeg, t.alpha_s = 54.3 * kDeg, t.lambda = 0.56;
  EXPECT_EQ(response::trim_limit_violation(t, input::TrimType::propulsive, 0.40).value_or(""),
            "trim: collective pitch theta_0 = 62.9 deg left its range [-20, 40] deg by 22.9 deg at "
            "advance_ratio 0.40");
  t.theta0 = 10 * kDeg;
  EXPECT_EQ(
      response::trim_limit_violation(t, input::TrimType::propulsive, 0.46).value_or(""),
      "trim: shaft tilt alpha_s = 54.3 deg left its range [-30, 30] deg by 24.3 deg at advance_ratio 0.46");
  EXPECT_EQ(response::trim_limit_violation(t, input::TrimType::wind_tunnel, 0.46).value_or(""),
            "trim: inflow ratio lambda = 0.56 left its range [-0.5, 0.5] by 0.06 at advance_ratio 0.46");
  t.lambda = 0.05;
  EXPECT_FALSE(response::trim_limit_violation(t, input::TrimType::wind_tunnel, 0.46));
  EXPECT_FALSE(response::trim_limit_violation(t, input::TrimType::prescribed, 0.46));
  t.theta0 = 400 * kDeg;  // a pitch is not periodic in the model: said with its turns
  EXPECT_EQ(response::trim_limit_violation(t, input::TrimType::wind_tunnel, 0.3).value_or(""),
            "trim: collective pitch theta_0 = 40.0 deg + 1 turn left its range [-20, 40] deg by 360 deg at "
            "advance_ratio 0.30");
}

// The propulsive sweep at C_W/σ 0.15 from hover to μ 0.5, from the case file's initial trim and from a
// far start within the input's ranges (θ0 40°, α_s 30°, λ 0.5) that Newton takes to the upper branch
// (θ0 50-70°, α_s 35-56°, C_T/σ 0.11-0.14). Every point either trims within the limits, balancing the
// vehicle (checked here, not by the solver's flag) with a thrust that is the weight tilted by the drag
// (|C_T/σ − C_W/σ| < 0.005), or ends with the line naming the limit.
TEST(TrimLimits, PropulsiveSweepTrimsWithinLimitsOrFailsNamingTheLimit) {
  const double mus[] = {0.0, 0.05, 0.10, 0.15, 0.20, 0.25, 0.30, 0.35, 0.40, 0.42, 0.44, 0.46, 0.48, 0.50};
  std::printf("| start | mu | theta0 | theta1c | theta1s | alpha_s | phi_s | CT/sigma | result |\n");
  int accepted = 0, refused = 0;
  for (const bool far : {false, true})
    for (const double mu : mus) {
      if (far && mu < 0.40) continue;
      const input::CaseInput c = far ? far_start(mu) : high_loading(mu);
      try {
        const auto a = pipeline::run(c, {true, false, false});
        const response::PeriodicResponse& r = *a.response;
        expect_within_limits(r.trim, mu);
        EXPECT_LT(test::equilibrium_error(c, r), 1e-6) << mu;
        EXPECT_NEAR(r.CT_over_sigma, kCW, 0.005) << mu;
        ++accepted;
        std::printf("| %s | %.2f | %.3f | %.3f | %.3f | %.3f | %.3f | %.5f | accepted |\n",
                    far ? "far" : "case", mu, r.trim.theta0 / kDeg, r.trim.theta1c / kDeg,
                    r.trim.theta1s / kDeg, r.trim.alpha_s / kDeg, r.trim.phi_s / kDeg, r.CT_over_sigma);
      } catch (const ConvergenceError& e) {
        const std::string msg = e.what();
        EXPECT_TRUE(std::regex_search(msg, kLimitLine)) << mu << ": " << msg;
        ++refused;
        std::printf("| %s | %.2f | exit 3: %s |\n", far ? "far" : "case", mu, msg.c_str());
      }
    }
  // From the case file the blade trims across the range; the far start finds the upper branch.
  EXPECT_GE(accepted, 14);
  EXPECT_GE(refused, 1);
}

// The user's point: from the far start at μ 0.40 Newton converges (the trim equations hold) on the upper
// branch with θ0 ≈ 69° — beyond the input's own range: refused, naming the collective.
TEST(TrimLimits, UpperBranchAtPointFourIsRefusedNamingTheCollective) {
  try {
    pipeline::run(far_start(0.40), {true, false, false});
    ADD_FAILURE() << "expected the upper-branch trim to be refused";
  } catch (const ConvergenceError& e) {
    const std::string msg = e.what();
    EXPECT_EQ(msg.rfind("trim: collective pitch theta_0 = ", 0), 0u) << msg;
    EXPECT_NE(msg.find("left its range [-20, 40] deg by"), std::string::npos) << msg;
    EXPECT_NE(msg.find("at advance_ratio 0.40"), std::string::npos) << msg;
  }
}

// The optimizer's points are analyses of pipeline::run through sensitivity::DesignPoint; a point whose
// trim leaves its limits throws there the ConvergenceError that optimize_rotor records as a failed point
// (and the optimizer backs off from, as from any failed analysis), not another error type.
TEST(TrimLimits, AnOutOfLimitDesignPointFailsAsAFailedAnalysis) {
  const input::CaseInput c = far_start(0.46);
  const pipeline::Problem problem = pipeline::make_problem(c);
  const section::DesignSpace space(c, problem.section_model);
  try {
    sensitivity::DesignPoint point(problem, space, space.x0(), false);
    ADD_FAILURE() << "expected a failed analysis";
  } catch (const ConvergenceError& e) {
    EXPECT_TRUE(std::regex_search(std::string(e.what()), kLimitLine)) << e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << "not a ConvergenceError: " << e.what();
  }
}

// The command line: the top points print every angle within (−180, 180] deg (JSON), exit 0 and no
// stall warning at the default c_l,stall = 1.2 (6 · 0.15 = 0.90); the far start exits 3 with one line.
TEST(TrimLimits, CliTopPointsPrintWrappedAnglesAndTheRefusalIsOneLine) {
  for (const char* mu : {"0.46", "0.48", "0.50"}) {
    const CliRun r = analyze({{"[flight]", std::string("advance_ratio = ") + mu}});
    ASSERT_EQ(r.status, 0) << mu << ": " << r.err;
    EXPECT_EQ(r.err.find("warning"), std::string::npos) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    for (const char* k : {"theta0_deg", "theta1c_deg", "theta1s_deg", "shaft_tilt_deg", "lateral_tilt_deg"}) {
      const double v = j["trim"][k].get<double>();
      EXPECT_GT(v, -180.0) << mu << " " << k;
      EXPECT_LE(v, 180.0) << mu << " " << k;
    }
    EXPECT_LE(std::abs(j["trim"]["shaft_tilt_deg"].get<double>()), 30.0) << mu;
    EXPECT_LE(std::abs(j["trim"]["lateral_tilt_deg"].get<double>()), 30.0) << mu;
  }
  const CliRun far = analyze({{"[flight]", "advance_ratio = 0.48"},
                              {"[trim]", "theta0_deg = 40.0"},
                              {"[trim]", "shaft_tilt_deg = 30.0"},
                              {"[trim]", "inflow_ratio = 0.5"}});
  EXPECT_EQ(far.status, 3) << far.err;
  EXPECT_TRUE(far.out.empty()) << far.out;
  ASSERT_FALSE(far.err.empty());
  EXPECT_EQ(far.err.find('\n'), far.err.size() - 1) << far.err;  // one line
  EXPECT_TRUE(std::regex_search(far.err, kLimitLine)) << far.err;
}

// Above aero.stall_lift_coefficient the trim warns on stderr with c̄_l = 6 C_T/σ (computed here from
// the JSON's C_T/σ), and still exits 0; a non-positive value is bad input (exit 2, naming the key).
TEST(TrimLimits, StallWarningAndItsKey) {
  const CliRun r =
      analyze({{"[flight]", "advance_ratio = 0.30"}, {"[aero]", "stall_lift_coefficient = 0.8"}});
  ASSERT_EQ(r.status, 0) << r.err;
  const double cl = 6.0 * nlohmann::json::parse(r.out)["trim"]["CT_over_sigma"].get<double>();
  char expected[64];
  std::snprintf(expected, sizeof expected, "6 C_T/sigma = %.3f exceeds the stall lift coefficient 0.8", cl);
  EXPECT_EQ(r.err.rfind("warning: trim: mean lift coefficient ", 0), 0u) << r.err;
  EXPECT_NE(r.err.find(expected), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << r.err;
  for (const char* bad : {"stall_lift_coefficient = 0.0", "stall_lift_coefficient = -1.0",
                          "stall_lift_coefficient = \"high\""}) {
    const CliRun b = analyze({{"[aero]", bad}});
    EXPECT_EQ(b.status, 2) << bad << ": " << b.err;
    EXPECT_NE(b.err.find("aero.stall_lift_coefficient"), std::string::npos) << b.err;
  }
}
