// One design over several flight conditions (sensitivity/condition_points.hpp, docs/optimization.md,
// "Several flight conditions"): the combined objective against single-condition analyses of each
// condition, the gradients of the combined objective and of <function>@<condition> against
// fourth-order central differences, the same numbers bit for bit at 1 and 2 threads, and the command
// line's JSON and refusals.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cli_runner.hpp"
#include "rotoropt/input/case_input.hpp"
#include "rotoropt/pipeline/analysis.hpp"
#include "rotoropt/section/design_space.hpp"
#include "rotoropt/sensitivity/condition_points.hpp"
#include "test_support.hpp"

using namespace rotoropt;

namespace {

input::CaseInput multipoint(double tolerance = 0.0) {
  input::CaseInput c = input::read_case(test::source_path("cases/boxbeam-multipoint.toml"));
  if (tolerance > 0.0) c.analysis.tolerance = tolerance;
  return c;
}

const std::vector<std::string> kFunctions = {"objective",        "objective@cruise",  "alpha_2L@hover",
                                             "alpha_1L@cruise",  "Fz4@high_speed",    "omega_1F@hover",
                                             "theta0@low_speed", "alpha_1T@low_speed"};

}  // namespace

// The combined objective is Σ w_i J_i / Σ w_i of the conditions analysed alone (pipeline::run of each
// condition_case), and with objective = "worst" the largest J_i of a weighted condition.
TEST(ConditionPoints, CombinedObjectiveOfTheConditionsAnalysedAlone) {
  for (auto form : {input::ConditionObjective::weighted, input::ConditionObjective::worst}) {
    input::CaseInput c = multipoint();
    c.optimization.objective = form;
    double sum = 0.0, weights = 0.0, worst = 0.0;
    for (std::size_t i = 0; i < c.conditions.size(); ++i) {
      const double J = pipeline::run(input::condition_case(c, i), {true, false, false}).hub->objective;
      const double w = c.conditions[i].weight;
      sum += w * J, weights += w;
      if (w > 0.0) worst = std::max(worst, J);
    }
    const sensitivity::ConditionProblems problems = sensitivity::make_condition_problems(c);
    const section::DesignSpace space(c, problems.conditions[0].problem.section_model);
    const sensitivity::ConditionPoints points(problems, space, space.x0(), false, 2, false);
    const double expected = form == input::ConditionObjective::worst ? worst : sum / weights;
    EXPECT_NEAR(points.objective(), expected, 1e-14 * expected);
  }
}

// d(objective)/dx and d(<function>@<condition>)/dx by direct and adjoint equal fourth-order central
// differences within 1e-5 of each function's largest entry (8 of the 30 variables; the analyses converged
// to 1e-11 so that the differences resolve them).
TEST(ConditionPoints, GradientsOfTheCombinedObjectiveAndOfEachConditionMatchDifferences) {
#if defined(ROTOROPT_SANITIZED)
  GTEST_SKIP() << "the single-condition gradient tests cover these code paths";
#endif
  const input::CaseInput c = multipoint(1e-11);
  const sensitivity::ConditionProblems problems = sensitivity::make_condition_problems(c);
  const section::DesignSpace space(c, problems.conditions[0].problem.section_model);
  const Eigen::VectorXd x0 = space.x0();
  sensitivity::ConditionPoints points(problems, space, x0, true, 2);
  const auto ids = points.function_ids(kFunctions);
  const Eigen::MatrixXd direct = points.gradients(ids, sensitivity::Method::direct).gradient;
  const Eigen::MatrixXd adjoint = points.gradients(ids, sensitivity::Method::adjoint).gradient;
  const std::vector<int> vars = {0, 4, 9, 13, 17, 21, 26, 29};
  Eigen::MatrixXd fd(static_cast<Eigen::Index>(ids.size()), static_cast<Eigen::Index>(vars.size()));
  for (std::size_t k = 0; k < vars.size(); ++k) {
    const int j = vars[k];
    const double h = 1e-3 * (space.upper()[j] - space.lower()[j]);
    Eigen::VectorXd f[4];
    const double steps[4] = {-2 * h, -h, h, 2 * h};
    for (int s = 0; s < 4; ++s) {
      Eigen::VectorXd x = x0;
      x[j] += steps[s];
      const sensitivity::ConditionPoints p(problems, space, x, true, 2, false);
      f[s] = p.values(ids);
    }
    fd.col(static_cast<Eigen::Index>(k)) = (f[0] - 8 * f[1] + 8 * f[2] - f[3]) / (12 * h);
  }
  for (Eigen::Index i = 0; i < fd.rows(); ++i) {
    double largest = 0.0, worst_d = 0.0, worst_a = 0.0;
    for (std::size_t k = 0; k < vars.size(); ++k)
      largest = std::max(largest, std::abs(fd(i, static_cast<Eigen::Index>(k))));
    for (std::size_t k = 0; k < vars.size(); ++k) {
      const Eigen::Index kk = static_cast<Eigen::Index>(k);
      worst_d = std::max(worst_d, std::abs(direct(i, vars[k]) - fd(i, kk)) / largest);
      worst_a = std::max(worst_a, std::abs(adjoint(i, vars[k]) - fd(i, kk)) / largest);
    }
    std::printf("%-20s largest %.3e  direct %.2e  adjoint %.2e\n",
                ids[static_cast<std::size_t>(i)].name.c_str(), largest, worst_d, worst_a);
    EXPECT_LT(worst_d, 1e-5) << ids[static_cast<std::size_t>(i)].name;
    EXPECT_LT(worst_a, 1e-5) << ids[static_cast<std::size_t>(i)].name;
  }
}

// The conditions on 1 and on 2 threads: the same values and gradients, bit for bit.
TEST(ConditionPoints, OneAndTwoThreadsGiveTheSameNumbersBitForBit) {
  const input::CaseInput c = multipoint();
  const sensitivity::ConditionProblems problems = sensitivity::make_condition_problems(c);
  const section::DesignSpace space(c, problems.conditions[0].problem.section_model);
  Eigen::MatrixXd g[2];
  Eigen::VectorXd v[2];
  for (int t = 0; t < 2; ++t) {
    sensitivity::ConditionPoints points(problems, space, space.x0(), true, t + 1);
    const auto ids = points.function_ids(kFunctions);
    v[t] = points.values(ids);
    g[t] = points.gradients(ids, sensitivity::Method::automatic).gradient;
  }
  EXPECT_TRUE(v[0] == v[1]);
  EXPECT_TRUE(g[0] == g[1]);
}

TEST(ConditionPoints, FunctionNamesNeedTheirCondition) {
  const input::CaseInput c = multipoint();
  const sensitivity::ConditionProblems problems = sensitivity::make_condition_problems(c);
  const section::DesignSpace space(c, problems.conditions[0].problem.section_model);
  const sensitivity::ConditionPoints points(problems, space, space.x0(), false, 1, false);
  EXPECT_THROW(points.function_ids({"Fz4"}), InputError);
  EXPECT_THROW(points.function_ids({"Fz4@climb"}), InputError);
  EXPECT_THROW(points.function_ids({"objective", "objective"}), InputError);
  const auto all = points.function_ids({});
  EXPECT_EQ(all.front().name, "objective");
  EXPECT_TRUE(std::any_of(all.begin(), all.end(), [](const auto& f) { return f.name == "Mz4@high_speed"; }));
}

// `analyze` of a multi-condition case: {"objective", "conditions": [{name, weight, the single-condition
// keys}]}, each condition's entry exactly `analyze --condition NAME` (its single-condition JSON); the
// unstable roots said in words; --condition refused where it cannot apply.
TEST(ConditionPoints, AnalyzeJsonOfEveryConditionAndOfOne) {
  const auto err = test::test_scratch("conditions_") / "err.txt";
  const std::string path = test::source_path("cases/boxbeam-multipoint.toml");
  const test::CliProcess all = test::run_cli("analyze " + path + " --json -", err);
  ASSERT_EQ(all.status, 0) << all.err;
  const nlohmann::json j = nlohmann::json::parse(all.out);
  ASSERT_TRUE(j.contains("objective"));
  ASSERT_EQ(j["conditions"].size(), 4u);
  double sum = 0.0, weights = 0.0;
  for (const auto& cj : j["conditions"]) {
    const std::string name = cj["name"];
    const test::CliProcess one = test::run_cli("analyze " + path + " --condition " + name + " --json -", err);
    ASSERT_EQ(one.status, 0) << one.err;
    nlohmann::json expected = cj;
    expected.erase("name");
    expected.erase("weight");
    EXPECT_EQ(nlohmann::json::parse(one.out), expected) << name;
    sum += cj["weight"].get<double>() * cj["objective"].get<double>(), weights += cj["weight"].get<double>();
  }
  EXPECT_NEAR(j["objective"].get<double>(), sum / weights, 1e-15);
  // The baseline box beam's 2L root is unstable at mu = 0.15 without structural damping: said in words.
  std::string text = test::file_text(test::source_path("cases/boxbeam.toml"));
  text.replace(text.find("advance_ratio = 0.30"), 20, "advance_ratio = 0.15");
  const auto low = test::test_scratch("conditions_") / "low.toml";
  { std::ofstream(low) << text; }
  const test::CliProcess lo = test::run_cli("analyze " + low.string(), err);
  ASSERT_EQ(lo.status, 0) << lo.err;
  EXPECT_NE(lo.out.find("unstable at this design: 2L alpha = +0.00068/rev"), std::string::npos) << lo.out;
  const test::CliProcess bad = test::run_cli("analyze " + path + " --condition climb", err);
  EXPECT_EQ(bad.status, 2);
  EXPECT_NE(bad.err.find("unknown flight condition \"climb\""), std::string::npos) << bad.err;
  const test::CliProcess none =
      test::run_cli("analyze " + test::source_path("cases/boxbeam.toml") + " --condition cruise", err);
  EXPECT_EQ(none.status, 2);
  EXPECT_NE(none.err.find("has no [[flight_conditions]]"), std::string::npos) << none.err;
  const test::CliProcess sens = test::run_cli("sensitivity " + path + " --functions Fz4", err);
  EXPECT_EQ(sens.status, 2);
  EXPECT_NE(sens.err.find("'Fz4@<condition>'"), std::string::npos) << sens.err;
}

// The shipped multi-point case converges to a feasible optimum, and each condition of optimum.toml,
// re-analysed by `analyze --condition NAME`, meets every constraint, with every root stable
// (docs/optimization.md, "The multi-point case").
TEST(ConditionPoints, MultipointOptimumMeetsEveryConstraintAtEveryCondition) {
#if defined(ROTOROPT_SANITIZED)
  GTEST_SKIP()
      << "an optimization of 20 iterations; the other optimizer tests cover its code under the sanitizer";
#endif
  const auto dir = test::test_scratch("multipoint_");
  const auto err = dir / "err.txt";
  std::filesystem::remove_all(dir / "run");
  const test::CliProcess run = test::run_cli(
      "optimize " + test::source_path("cases/boxbeam-multipoint.toml") + " --out " + (dir / "run").string(),
      err);
  ASSERT_EQ(run.status, 0) << run.out << run.err;
  EXPECT_NE(run.out.find("every root of every condition is stable at the optimum"), std::string::npos)
      << run.out;
  const std::string optimum = (dir / "run" / "optimum.toml").string();
  const double tol = 1e-5;  // the feasibility tolerance on each scaled constraint
  for (const char* name : {"hover", "low_speed", "cruise", "high_speed"}) {
    const test::CliProcess a =
        test::run_cli("analyze " + optimum + " --condition " + name + " --json -", err);
    ASSERT_EQ(a.status, 0) << a.err;
    const nlohmann::json j = nlohmann::json::parse(a.out);
    for (const auto& r : j["stability"]) {
      const std::string label = r["label"];
      const double alpha = r["real"];
      EXPECT_LT(alpha, 0.0) << label << "@" << name;
      EXPECT_LE(alpha + 0.0005, tol * 0.01) << label << "@" << name;
      if (std::string(name) == "cruise" && (label == "1L" || label == "1F" || label == "1T")) {
        EXPECT_LE(alpha + 0.02, tol * 0.01) << label << "@cruise";
      }
    }
    for (const auto& f : j["frequencies"]) {
      const std::string label = f["label"];
      const double w = f["per_rev"];
      if (label == "1L") {
        EXPECT_TRUE(w >= 0.60 * (1 - tol) && w <= 0.80 * (1 + tol)) << w;
      }
      if (label == "1F") {
        EXPECT_TRUE(w >= 1.08 * (1 - tol) && w <= 1.18 * (1 + tol)) << w;
      }
      if (label == "1T") {
        EXPECT_TRUE(w >= 2.50 * (1 - tol) && w <= 6.50 * (1 + tol)) << w;
      }
    }
  }
  const test::CliProcess m = test::run_cli("modes " + optimum + " --json -", err);
  ASSERT_EQ(m.status, 0) << m.err;
  EXPECT_GE(nlohmann::json::parse(m.out)["autorotation_inertia_ratio"].get<double>(), 0.90 * (1 - tol));
  const nlohmann::json h = nlohmann::json::parse(test::file_text(dir / "run" / "history.json"));
  EXPECT_TRUE(h["unstable_roots"].empty());
  EXPECT_EQ(h["conditions"].size(), 4u);
}

// objective = "worst": min–max by a bound variable t (docs/optimization.md). At the optimum the bound
// equals the largest J_i of a weighted condition (the active J_i ≤ t), and the optimum's worst J is
// below the initial design's.
TEST(ConditionPoints, WorstObjectiveByABoundVariable) {
#if defined(ROTOROPT_SANITIZED)
  GTEST_SKIP()
      << "an optimization of 20 iterations; the other optimizer tests cover its code under the sanitizer";
#endif
  const auto dir = test::test_scratch("worst_");
  std::string text = test::file_text(test::source_path("cases/boxbeam-multipoint.toml"));
  text.replace(text.find("objective = \"weighted\""), 22, "objective = \"worst\"");
  { std::ofstream(dir / "worst.toml") << text; }
  std::filesystem::remove_all(dir / "run");
  const test::CliProcess run = test::run_cli(
      "optimize " + (dir / "worst.toml").string() + " --out " + (dir / "run").string(), dir / "err.txt");
  ASSERT_EQ(run.status, 0) << run.out << run.err;
  const nlohmann::json h = nlohmann::json::parse(test::file_text(dir / "run" / "history.json"));
  EXPECT_EQ(h["objective_form"], "worst");
  double worst0 = 0.0, worst1 = 0.0;
  for (const auto& c : h["conditions"])
    if (c["weight"].get<double>() > 0.0)
      worst0 = std::max(worst0, c["objective_initial"].get<double>()),
      worst1 = std::max(worst1, c["objective_optimum"].get<double>());
  EXPECT_NEAR(h["initial"]["objective"].get<double>(), worst0, 1e-15);
  EXPECT_NEAR(h["optimum"]["objective"].get<double>(), worst1, 1e-15);
  EXPECT_LT(worst1, 0.5 * worst0);
  // The kept iteration's t, the optimizer's objective, is the worst J there (to the feasibility tolerance).
  const int kept = h["kept"]["iteration"];
  const double t = h["iterations"][static_cast<std::size_t>(kept)]["objective"];
  EXPECT_NEAR(t, worst1, 1e-5 * worst0) << t;
  bool bound_active = false;
  for (const auto& a : h["iterations"][static_cast<std::size_t>(kept)]["active"])
    bound_active = bound_active || a.get<std::string>().find("<= t") != std::string::npos;
  EXPECT_TRUE(bound_active);
}
