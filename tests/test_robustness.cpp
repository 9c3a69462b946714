// Robustness, solver side: every iterative loop bounded and NaN-safe. Hostile values go in through the
// library API (an optimizer reaches designs no input range covers); each must end in a
// ConvergenceError (exit 3) naming the stage, quickly, never a hang, another exception or NaN.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>
#include <algorithm>
#include <chrono>

#include <climits>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <numeric>
#include <random>
#include <sstream>

#include "rotoropt/aero/airloads.hpp"
#include "rotoropt/core/assignment.hpp"
#include "rotoropt/core/errors.hpp"
#include "rotoropt/core/jet.hpp"
#include "rotoropt/input/case_input.hpp"
#include "rotoropt/pipeline/analysis.hpp"
#include "test_support.hpp"

using namespace rotoropt;

namespace {

const double kNaN = std::numeric_limits<double>::quiet_NaN();

input::CaseInput shipped(const char* name) {
  return input::read_case(test::source_path(std::string("cases/") + name));
}

// The wall-time limits detect hangs and unbounded work, not slowness: they are multiplied by
// ROTOROPT_TIME_SCALE (scripts/valgrind_subset.sh sets 100), and by 10 under AddressSanitizer, which
// runs these analyses 5-10 times slower (12 s against a 10 s limit on a loaded machine).
double time_scale() {
#if defined(ROTOROPT_SANITIZED)
  constexpr double kBuild = 10.0;
#else
  constexpr double kBuild = 1.0;
#endif
  const char* s = std::getenv("ROTOROPT_TIME_SCALE");
  return kBuild * (s ? std::max(1.0, std::atof(s)) : 1.0);
}

// Runs the full analysis (with stability) and returns the ConvergenceError's message; fails the
// test on success, on any other exception, or when it takes more than `seconds`.
std::string convergence_error(const input::CaseInput& c, double seconds = 30.0) {
  const auto t0 = std::chrono::steady_clock::now();
  std::string msg;
  try {
    pipeline::run(c);
    ADD_FAILURE() << "expected ConvergenceError";
  } catch (const ConvergenceError& e) {
    msg = e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << "not a ConvergenceError (exit 1): " << e.what();
  }
  const double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_LT(dt, seconds * time_scale()) << msg;
  EXPECT_EQ(msg.find("nan"), std::string::npos) << msg;
  return msg;
}

bool has(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

// Brute force over all injective maps rows → columns: the reference for the Hungarian solver.
double brute_force_cost(const Eigen::MatrixXd& C) {
  std::vector<int> cols(C.cols());
  std::iota(cols.begin(), cols.end(), 0);
  double best = 1e300;
  do {
    double s = 0.0;
    for (int i = 0; i < C.rows(); ++i) s += C(i, cols[i]);
    best = std::min(best, s);
  } while (std::next_permutation(cols.begin(), cols.end()));
  return best;
}

}  // namespace

TEST(Robustness, AssignmentMatchesBruteForceAndRefusesNaN) {
  std::mt19937 rng(8);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  for (int trial = 0; trial < 20; ++trial) {
    const int n = 1 + trial % 5, m = n + trial % 3;
    Eigen::MatrixXd C(n, m);
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < m; ++j) C(i, j) = U(rng) * (trial % 2 ? 1e300 : 1.0);  // 1e300: overflow-safe
    const std::vector<int> a = solve_assignment(C);
    double s = 0.0;
    std::vector<bool> used(m, false);
    for (int i = 0; i < n; ++i) {
      ASSERT_GE(a[i], 0);
      EXPECT_FALSE(used[a[i]]);
      used[a[i]] = true;
      s += C(i, a[i]);
    }
    EXPECT_NEAR(s, brute_force_cost(C), 1e-12 * std::max(1.0, std::abs(s)));
  }
  Eigen::MatrixXd C = Eigen::MatrixXd::Random(4, 4);
  C(2, 1) = kNaN;  // looped forever before
  EXPECT_THROW(solve_assignment(C), ConvergenceError);
  C(2, 1) = std::numeric_limits<double>::infinity();
  EXPECT_THROW(solve_assignment(C), ConvergenceError);
}

// κ_x in the smooth form equals Drees's (4/3)(1 − cos χ − 1.8 μ²)/sin χ, χ = atan2(μ, λ), where the
// latter is defined, and its λ-derivative (Jet) equals central differences, also in hover.
TEST(Robustness, DreesInflowSmoothFormMatchesDreesAndIsDifferentiableInHover) {
  aero::AeroModel a;
  a.inflow = input::InflowModel::drees;
  const double r = 0.7, psi = 0.4, ls = 0.01;
  for (double mu : {0.05, 0.2, 0.4})
    for (double lam : {0.02, 0.05, 0.12, -0.03}) {
      a.advance_ratio = mu;
      const double chi = std::atan2(mu, lam);
      const double kx = (4.0 / 3.0) * (1.0 - std::cos(chi) - 1.8 * mu * mu) / std::sin(chi);
      const double ref = ls + (lam - ls) * (1.0 + kx * r * std::cos(psi) - 2.0 * mu * r * std::sin(psi));
      EXPECT_NEAR(aero::inflow_at<double>(a, lam, ls, r, psi), ref, 1e-14) << mu << " " << lam;
    }
  for (double mu : {0.0, 0.3}) {
    a.advance_ratio = mu;
    const double lam = 0.05, h = 1e-6;
    const Jet<1> J = aero::inflow_at<Jet<1>>(a, Jet<1>(lam, 0), Jet<1>(ls), r, psi);
    const double fd =
        (aero::inflow_at<double>(a, lam + h, ls, r, psi) - aero::inflow_at<double>(a, lam - h, ls, r, psi)) /
        (2 * h);
    EXPECT_TRUE(std::isfinite(J.a) && std::isfinite(J.v[0])) << mu;
    EXPECT_NEAR(J.v[0], fd, 1e-8) << mu;
  }
  a.advance_ratio = 0.0;  // hover: κ_x = κ_y = 0, the inflow is uniform
  EXPECT_NEAR(aero::inflow_at<double>(a, 0.05, 0.0, r, psi), 0.05, 1e-16);
}

// Hover with Drees inflow (NaN before): the same trim as uniform inflow, since κ = 0 at μ = 0.
TEST(Robustness, DreesHoverTrimsLikeUniformHover) {
  for (const char* name : {"generic.toml", "boxbeam.toml"}) {
    auto c = shipped(name);
    c.flight->advance_ratio = 0.0;
    const auto u = pipeline::run(c, {true, false, false});
    c.aero->inflow = input::InflowModel::drees;
    const auto d = pipeline::run(c, {true, false, false});
    EXPECT_NEAR(d.response->trim.theta0, u.response->trim.theta0, 1e-9) << name;
    EXPECT_NEAR(d.response->trim.lambda, u.response->trim.lambda, 1e-9) << name;
    // Momentum theory in hover: λ = √(C_T / 2), C_T = σ C_W/σ.
    EXPECT_NEAR(d.response->trim.lambda, std::sqrt(c.aero->solidity * c.trim->CW_over_sigma / 2), 1e-6);
  }
}

TEST(Robustness, HostileStructureEndsInANamedConvergenceError) {
  auto c = shipped("generic.toml");
  c.blade.properties.km2.values = {1e300};  // k_m2² overflows: exit 1 before
  std::string msg = convergence_error(c);
  EXPECT_TRUE(has(msg, "rotating modes: non-finite") && has(msg, "element 1")) << msg;

  c = shipped("generic.toml");
  c.blade.properties.mass.values = {1e300};  // axial ω² = EA-term / m − 1 → −1: hung before
  msg = convergence_error(c);
  EXPECT_TRUE(has(msg, "rotating modes") && has(msg, "divergent")) << msg;

  c = shipped("generic.toml");
  c.blade.properties.EIy.values = {1e300};  // hung before
  msg = convergence_error(c);
  EXPECT_FALSE(msg.empty());
}

// The other hostile trim and flight values: each ends in exit 3, quickly, and names a stage.
TEST(Robustness, HostileTrimAndFlightEndInANamedConvergenceError) {
  struct Repro {
    const char* what;
    std::function<void(input::CaseInput&)> edit;
  };
  const std::vector<Repro> repros = {
      {"theta1c_deg = 1e6", [](input::CaseInput& c) { c.trim->theta1c_deg = 1e6; }},
      {"advance_ratio = 0.999", [](input::CaseInput& c) { c.flight->advance_ratio = 0.999; }},
      {"CW_over_sigma = 1.0", [](input::CaseInput& c) { c.trim->CW_over_sigma = 1.0; }},
      {"eg = 0.5", [](input::CaseInput& c) { c.blade.properties.eg.values = {0.5}; }},
      {"theta0_deg = NaN", [](input::CaseInput& c) { c.trim->theta0_deg = kNaN; }},
  };
  for (const auto& r : repros) {
    auto c = shipped("generic.toml");
    r.edit(c);
    const std::string msg = convergence_error(c);
    EXPECT_TRUE(has(msg, "trim") || has(msg, "periodic response") || has(msg, "Floquet") ||
                has(msg, "rotating modes"))
        << r.what << ": " << msg;
  }
}

// A NaN inside the blade model is caught at the first residual, named by iteration, mode and node.
TEST(Robustness, NonFiniteResidualIsNamed) {
  const auto c = shipped("generic.toml");
  auto a = pipeline::run(c, {false, false, false});
  auto blade = response::make_blade_model(c, a.mesh, a.structure, a.sections, c.analysis.modes);
  blade.sections[2].mass = kNaN;
  try {
    response::solve_periodic_response(blade, response::make_vehicle_model(c), response::initial_trim(c),
                                      response::make_response_settings(c));
    FAIL() << "expected ConvergenceError";
  } catch (const ConvergenceError& e) {
    const std::string msg = e.what();
    EXPECT_TRUE(has(msg, "periodic response: non-finite") && has(msg, "iteration 0") && has(msg, "time node"))
        << msg;
  }
}

// A NaN base state reaches the Floquet stage: named, never passed to the eigen-solver (whose
// eigenvalues were then uninitialised memory) or the assignment.
TEST(Robustness, NonFiniteFloquetInputIsNamed) {
  const auto c = shipped("boxbeam.toml");
  auto a = pipeline::run(c, {true, false, false});
  a.response->harmonics(1, 3) = kNaN;
  const stability::PerturbationModel pm(*a.blade, a.mesh, a.structure.modes, *a.response,
                                        c.analysis.stability_modes);
  try {
    stability::floquet_stability(
        pm, {c.analysis.stability_modes, c.analysis.floquet_steps, c.analysis.floquet_samples});
    FAIL() << "expected ConvergenceError";
  } catch (const ConvergenceError& e) {
    EXPECT_TRUE(has(e.what(), "Floquet stability: non-finite")) << e.what();
  }
}

// tolerance = 1e300 reported "converged in 0 iterations" with a trim residual of 0.49: the solver
// takes no tolerance looser than kLoosestTolerance, so the vehicle balances to 1e-3 (checked here
// from the mean hub loads, independently of the solver's residual).
TEST(Robustness, HugeToleranceDoesNotReportAnUnbalancedTrim) {
  auto c = shipped("generic.toml");
  c.analysis.tolerance = 1e300;
  const auto a = pipeline::run(c, {true, false, false});
  const auto& r = *a.response;
  EXPECT_GE(r.iterations, 1);
  const double Fc = c.aero->lock_number * c.rotor.blades / (3 * c.aero->cl_alpha);
  const double W = c.trim->CW_over_sigma * Fc, as = r.trim.alpha_s, ps = r.trim.phi_s;
  const auto& F = r.hub_mean;
  const double Fz_level = std::sin(as) * F[0] + std::cos(as) * (-std::sin(ps) * F[1] + std::cos(ps) * F[2]);
  EXPECT_LT(std::abs(Fz_level - W) / W, response::kLoosestTolerance);
}

// No stagnation test before: max_iterations = INT_MAX with tolerance 1e-300 ran past 60 s.
TEST(Robustness, UnreachableToleranceStopsAtStagnation) {
  auto c = shipped("generic.toml");
  c.analysis.tolerance = 1e-300;
  c.analysis.max_iterations = INT_MAX;
  const std::string msg = convergence_error(c, 5.0);
  EXPECT_TRUE(has(msg, "stagnated")) << msg;
}

// A path-dependent outcome, now fixed: the generic case at μ = 0.999 exited 1 for 13–15-character paths
// and hung for 19–47 (uninitialised eigenvalues of a failed EigenSolver, docs/model.md). Now every
// path gives exit 3 and the same message: no trim beyond the fold. μ = 0.45 takes the same route
// (direct failure, continuation, fold) and stays valid should the input ranges refuse 0.999 (exit 2).
TEST(Robustness, PathLengthDoesNotChangeTheOutcome) {
  std::ifstream in(test::source_path("cases/generic.toml"));
  std::stringstream text;
  text << in.rdbuf();
  const std::string generic = text.str();
  const auto at = generic.find("advance_ratio = 0.30");
  ASSERT_NE(at, std::string::npos);
  const std::string tag = std::to_string(::getpid() % 10000 + 10000).substr(1);  // 4 digits
  for (const char* mu : {"0.999", "0.45"}) {
    std::string toml = generic;
    toml.replace(at, 20, std::string("advance_ratio = ") + mu);
    std::string first;
    for (int len : {15, 19, 30}) {
      const std::string path = "/tmp/r" + tag + std::string(len - 15, 'q') + ".toml";
      ASSERT_EQ(static_cast<int>(path.size()), len);
      std::ofstream(path) << toml;
      const std::string err = path + ".err";
      FILE* p = popen((std::string(ROTOROPT_CLI) + " analyze " + path + " >/dev/null 2>" + err).c_str(), "r");
      ASSERT_NE(p, nullptr);
      const int st = pclose(p);
      std::ifstream e(err);
      const std::string msg((std::istreambuf_iterator<char>(e)), {});
      std::filesystem::remove(path);
      std::filesystem::remove(err);
      ASSERT_TRUE(WIFEXITED(st));
      if (WEXITSTATUS(st) == 2 && std::string(mu) == "0.999") break;  // refused as input: fine
      EXPECT_EQ(WEXITSTATUS(st), 3) << "mu " << mu << ", path length " << len << ": " << msg;
      EXPECT_EQ(msg.rfind("not converged: no propulsive trim beyond mu = 0.41", 0), 0u) << msg;
      if (first.empty()) first = msg;
      EXPECT_EQ(msg, first) << "mu " << mu << ", path length " << len;
    }
  }
}

// A section whose inertia about its c.g. is negative (e_g = 0.5 R with k_m of 0.02 R) makes M indefinite:
// the mode stage says so instead of solving with a failed Cholesky factorisation.
TEST(Robustness, IndefiniteMassMatrixIsNamed) {
  auto c = shipped("generic.toml");
  c.blade.properties.eg.values = {0.5};
  const auto mesh = structure::make_blade_mesh(c);
  const auto sm = section::make_section_model(c);
  try {
    structure::analyze_structure(mesh, section::element_sections<double>(sm, section::initial_design(c)));
    FAIL() << "expected ConvergenceError";
  } catch (const ConvergenceError& e) {
    EXPECT_TRUE(has(e.what(), "mass matrix is not positive definite")) << e.what();
  }
}
