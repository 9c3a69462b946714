// Trim envelope (docs/model.md, "Trim envelope"): propulsive trim across the speed range, both shipped
// blades, uniform and Drees inflow (stability skipped). Every trim is checked against the vehicle's
// equilibrium written here independently of the solver; the limit is a fold of the trim branch, shown by two
// distinct trims (each balancing the vehicle) just below it and none just above. The printed table is the one
// in docs/model.md ("Trim envelope").
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>

#include "reference/trim_equilibrium.hpp"
#include "rotoropt/core/errors.hpp"
#include "rotoropt/input/case_input.hpp"
#include "rotoropt/pipeline/analysis.hpp"
#include "rotoropt/pipeline/trim_continuation.hpp"
#include "test_support.hpp"

using namespace rotoropt;

namespace {

constexpr double kRad = 180.0 / std::numbers::pi;

input::CaseInput envelope_case(const char* name, input::InflowModel inflow, double mu) {
  auto c = input::read_case(test::source_path(std::string("cases/") + name));
  c.aero->inflow = inflow;
  c.flight->advance_ratio = mu;
  return c;
}

const char* inflow_name(input::InflowModel m) {
  return m == input::InflowModel::uniform ? "uniform" : "Drees";
}

}  // namespace

// μ = 0 … 0.40 converge directly from the case file's initial trim and balance the vehicle; the
// analysis at μ = 0.42 ends in "no propulsive trim beyond μ = 0.41x" (exit 3).
TEST(TrimEnvelope, PropulsiveTrimConvergesToPointFourAndEndsAtAFold) {
#if defined(ROTOROPT_SANITIZED)
  // The sanitizer looks for memory errors: the generic blade's sweep runs the same continuation code.
  for (const char* name : {"generic.toml"})
#else
  for (const char* name : {"generic.toml", "boxbeam.toml"})
#endif
    for (auto inflow : {input::InflowModel::uniform, input::InflowModel::drees}) {
      double theta0_prev = -1.0;
      for (double mu : {0.0, 0.1, 0.2, 0.3, 0.35, 0.4, 0.41}) {
        const auto c = envelope_case(name, inflow, mu);
        const auto a = pipeline::run(c, {true, false, false});
        const auto& t = a.response->trim;
        EXPECT_LT(test::equilibrium_error(c, *a.response), 1e-6) << name << " mu " << mu;
        if (mu >= 0.3) {
          EXPECT_GT(t.theta0, theta0_prev) << "collective rises with speed on the back side";
        }
        theta0_prev = t.theta0;
        std::printf("| %s | %s | %.2f | %.3f | %.3f | %.3f |\n", name, inflow_name(inflow), mu,
                    t.theta0 * kRad, t.theta1s * kRad, t.alpha_s * kRad);
      }
      const auto c = envelope_case(name, inflow, 0.42);
      try {
        pipeline::run(c, {true, false, false});
        ADD_FAILURE() << name << ": expected no trim at mu = 0.42";
      } catch (const ConvergenceError& e) {
        const std::string msg = e.what();
        EXPECT_EQ(msg.rfind("no propulsive trim beyond mu = 0.41", 0), 0u) << msg;
        EXPECT_NE(msg.find("fold"), std::string::npos) << msg;
        std::printf("| %s | %s | 0.42 | exit 3: %s |\n", name, inflow_name(inflow),
                    msg.substr(0, 120).c_str());
      }
    }
}

// The hallmark of a fold: below the limit two trims coexist. The continuation passes the fold; from
// its last (upper-branch) point Newton converges at μ_limit − 0.004 to a second trim with a larger
// shaft tilt, and both balance the vehicle. Above the limit neither start converges.
TEST(TrimEnvelope, TwoTrimsBelowTheFoldNoneAbove) {
  for (const char* name : {"generic.toml", "boxbeam.toml"}) {
    auto c = envelope_case(name, input::InflowModel::uniform, 0.3);
    const auto base = pipeline::run(c, {false, false, false});
    auto blade = response::make_blade_model(c, base.mesh, base.structure, base.sections, c.analysis.modes);
    const auto vehicle = response::make_vehicle_model(c);
    auto settings = response::make_response_settings(c);
    settings.keep_tangent = false;
    const auto path =
        pipeline::continue_propulsive_trim(blade, vehicle, response::initial_trim(c), settings, 0.3, 0.6);
    ASSERT_TRUE(path.fold) << path.reason;
    ASSERT_GT(path.mu_limit, 0.40);
    ASSERT_LT(path.mu_limit, 0.42);
    const response::TrimVariables upper = path.branch.back().trim;  // past the fold
    ASSERT_LT(path.branch.back().mu, path.mu_limit);

    c.flight->advance_ratio = blade.aero.advance_ratio = path.mu_limit - 0.004;
    const auto lower = response::solve_periodic_response(blade, vehicle, response::initial_trim(c), settings);
    auto warm = settings;
    warm.initial_nodes = path.branch.back().nodes;
    const auto second = response::solve_periodic_response(blade, vehicle, upper, warm);
    EXPECT_LT(test::equilibrium_error(c, lower), 1e-6) << name;
    EXPECT_LT(test::equilibrium_error(c, second), 1e-6) << name;
    EXPECT_GT(second.trim.alpha_s - lower.trim.alpha_s, 2.0 / kRad) << name << ": the same trim twice";
    std::printf("%s: fold at mu %.4f; at mu %.4f shaft tilt %.2f and %.2f deg, theta0 %.2f and %.2f deg\n",
                name, path.mu_limit, c.flight->advance_ratio, lower.trim.alpha_s * kRad,
                second.trim.alpha_s * kRad, lower.trim.theta0 * kRad, second.trim.theta0 * kRad);

    blade.aero.advance_ratio = path.mu_limit + 0.004;
    for (const auto& start : {response::initial_trim(c), upper, path.at_limit.trim})
      EXPECT_THROW(response::solve_periodic_response(blade, vehicle, start, settings), ConvergenceError)
          << name;
    EXPECT_THROW(response::solve_periodic_response(blade, vehicle, upper, warm), ConvergenceError) << name;
  }
}

// When the direct solution fails below the fold (here: too few iterations allowed for the poor start
// at μ = 0.405), the analysis continues from μ = 0.3 and reaches the case's μ: the same trim as the
// direct solution given enough iterations, and it balances the vehicle.
TEST(TrimEnvelope, ContinuationReachesATrimTheDirectSolutionMisses) {
  auto c = envelope_case("generic.toml", input::InflowModel::uniform, 0.405);
  const auto reference = pipeline::run(c, {true, false, false});
  c.analysis.max_iterations = 11;
  {
    const auto base = pipeline::run(c, {false, false, false});
    const auto blade =
        response::make_blade_model(c, base.mesh, base.structure, base.sections, c.analysis.modes);
    EXPECT_THROW(
        response::solve_periodic_response(blade, response::make_vehicle_model(c), response::initial_trim(c),
                                          response::make_response_settings(c)),
        ConvergenceError);
  }
  const auto a = pipeline::run(c, {true, false, false});
  EXPECT_LT(test::equilibrium_error(c, *a.response), 1e-6);
  EXPECT_NEAR(a.response->trim.theta0, reference.response->trim.theta0, 1e-7);
  EXPECT_NEAR(a.response->trim.alpha_s, reference.response->trim.alpha_s, 1e-7);
}

// At a free-stream speed V (flight.flight_speed) the trim is a function of the speed the user sets: the
// fold in the hub-plane μ is gone. Both blades trim directly from V = 0 to 0.45 and balance the vehicle,
// and each trim equals the fixed-μ trim at the μ = V cos α_s it found (V ≤ 0.4, where the fixed-μ
// branch is single-valued).
TEST(TrimEnvelope, FreeStreamSpeedTrimsWithoutAFoldAndMatchesTheFixedMuTrim) {
#if defined(ROTOROPT_SANITIZED)
  for (const char* name : {"generic.toml"})
#else
  for (const char* name : {"generic.toml", "boxbeam.toml"})
#endif
  {
    double tilt_prev = -1.0;
    for (double V : {0.0, 0.1, 0.2, 0.3, 0.4, 0.45}) {
      auto c = input::read_case(test::source_path(std::string("cases/") + name));
      c.flight->flight_speed = V;
      c.analysis.tolerance = 1e-11;  // near the fixed-μ fold α_s is sensitive to μ
      const auto a = pipeline::run(c, {true, false, false});
      const auto& t = a.response->trim;
      EXPECT_LT(test::equilibrium_error(c, *a.response), 1e-6) << name << " V " << V;
      EXPECT_GT(t.alpha_s, tilt_prev) << name << ": the shaft tilts further forward with speed";
      tilt_prev = t.alpha_s;
      if (V > 0.4) continue;
      auto fixed = c;
      fixed.flight->flight_speed.reset();
      fixed.flight->advance_ratio = V * std::cos(t.alpha_s);
      const auto b = pipeline::run(fixed, {true, false, false});
      EXPECT_NEAR(b.response->trim.alpha_s * kRad, t.alpha_s * kRad, 1e-6) << name << " V " << V;
      EXPECT_NEAR(b.response->trim.theta0 * kRad, t.theta0 * kRad, 1e-6) << name << " V " << V;
      EXPECT_NEAR(b.hub->objective, a.hub->objective, 1e-6 * a.hub->objective + 1e-14) << name << " V " << V;
      std::printf("| %s | %.2f | mu %.4f | theta0 %.3f | alpha_s %.3f |\n", name, V,
                  fixed.flight->advance_ratio, t.theta0 * kRad, t.alpha_s * kRad);
    }
  }
}
