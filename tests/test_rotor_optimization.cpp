// The rotor problem as the optimizer sees it (optimize/rotor_optimization.hpp): the scaled objective
// and constraints and their gradients, against central differences of the same scaled functions, and
// the constraint values against their definitions computed here from the analysis.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>

#include "rotoropt/input/case_input.hpp"
#include "rotoropt/optimize/rotor_optimization.hpp"
#include "rotoropt/pipeline/analysis.hpp"
#include "rotoropt/section/design.hpp"
#include "rotoropt/section/design_space.hpp"
#include "rotoropt/sensitivity/function_id.hpp"
#include "test_support.hpp"

using namespace rotoropt;

namespace {

#if defined(ROTOROPT_SANITIZED)
constexpr int kEvery = 10;         // the sanitizer looks for memory errors: variables 0, 10, 20,
constexpr bool kSanitized = true;  // at the initial design only
#else
constexpr int kEvery = 5;  // variables 0, 5, …, 25: each of the six kinds once (the code is one per column)
constexpr bool kSanitized = false;
#endif

}  // namespace

// Box-beam case 3 (stability margins, frequency windows, autorotation): the gradients of J/J₀ and of
// every scaled constraint with respect to x̃ against 4th-order central differences, at the initial
// design and at a seeded random interior point, within 1e-5 of each row's largest entry.
TEST(RotorOptimization, ScaledGradientsMatchCentralDifferences) {
  input::CaseInput c = input::read_case(test::source_path("cases/boxbeam-case3.toml"));
  c.analysis.tolerance = 1e-12;
  c.analysis.max_iterations = 80;
  const pipeline::Problem problem = pipeline::make_problem(c);
  const section::DesignSpace space(c, problem.section_model);
  optimize::RotorOptimizationOptions o;
  o.max_iterations = 1;
  bool checked = false;
  o.before_minimize = [&](const optimize::Problem& p) {
    std::mt19937 rng(12);
    std::uniform_real_distribution<double> u(0.2, 0.8);
    Eigen::VectorXd xr(p.x0.size());
    for (Eigen::Index j = 0; j < xr.size(); ++j) xr[j] = u(rng);
    std::vector<Eigen::VectorXd> points = {p.x0};
    if (!kSanitized) points.push_back(xr);
    for (const Eigen::VectorXd& x : points) {
      const optimize::Evaluation e = p.evaluate(x, true);
      ASSERT_TRUE(e.ok) << e.failure;
      ASSERT_EQ(e.g.size(), p.constraints);
      const int m = p.constraints, n = static_cast<int>(x.size());
      Eigen::MatrixXd fd(1 + m, n), an(1 + m, n);
      an.row(0) = e.df.transpose();
      an.bottomRows(m) = e.dg;
      std::vector<int> cols;
      for (int j = 0; j < n; j += kEvery) cols.push_back(j);
      // Steps: 1e-4 of the range for J and the stability constraints; 2e-3 for the frequency and
      // autorotation rows (4-10 in this case's order), whose eigen-solution noise a smaller step would
      // amplify (as in test_direct_sensitivity.cpp).
      for (const double h : {1e-4, 2e-3}) {
        for (int j : cols) {
          Eigen::VectorXd v[4];
          const double st[4] = {2 * h, h, -h, -2 * h};
          for (int s = 0; s < 4; ++s) {
            Eigen::VectorXd xs = x;
            xs[j] += st[s];
            const optimize::Evaluation es = p.evaluate(xs, false);
            ASSERT_TRUE(es.ok) << es.failure;
            v[s].resize(1 + m);
            v[s][0] = es.f;
            v[s].tail(m) = es.g;
          }
          const Eigen::VectorXd d = (-v[0] + 8 * v[1] - 8 * v[2] + v[3]) / (12 * h);
          if (h < 1e-3)
            fd.col(j) = d;
          else
            fd.col(j).tail(m - 3) = d.tail(m - 3);
        }
      }
      for (int i = 0; i <= m; ++i) {
        double ref = 0.0, worst = 0.0;
        for (int j : cols) ref = std::max(ref, std::abs(fd(i, j)));
        for (int j : cols) worst = std::max(worst, std::abs(an(i, j) - fd(i, j)));
        std::printf("  %s %d: %.2e of %.3e\n", i == 0 ? "J/J0" : "g", i, worst / std::max(ref, 1e-300), ref);
        EXPECT_LT(worst, 1e-5 * std::max(ref, 1e-12)) << "row " << i;
      }
    }
    // The constraint values by their definitions (docs/optimization.md), from an analysis here.
    const pipeline::Analysis a = pipeline::run(problem, space.full_design(space.x0()), {true, true, false});
    const optimize::Evaluation e0 = p.evaluate(p.x0, false);
    EXPECT_NEAR(e0.f, 1.0, 1e-12);
    const double alpha_1L = a.stability->find("1L")->real;
    EXPECT_NEAR(e0.g[0], (alpha_1L + 0.02) / 0.01 + 1e-6, 1e-9);
    checked = true;
  };
  optimize::optimize_rotor(problem, space, o);
  EXPECT_TRUE(checked);
}

// Case 3 with Pitt–Peters inflow: the 2 % margin on a mode is one constraint per multiblade root of it
// (collective, progressive, regressive, differential), each on that root's α as the analysis gives it.
TEST(RotorOptimization, DynamicInflowMarginHoldsEveryMultibladeRootOfTheMode) {
  const input::CaseInput c = input::read_case(test::source_path("cases/boxbeam-case3-pitt-peters.toml"));
  const pipeline::Analysis a = pipeline::run(c, section::initial_design(c), {true, true, false});
  ASSERT_TRUE(a.multiblade);
  const std::vector<optimize::BehaviourConstraint> cs = optimize::behaviour_constraints(c, a);
  int stability = 0;
  for (const std::string label : {"1L", "1F", "1T"})
    for (const std::string type : {"collective", "progressive", "regressive", "differential"}) {
      const std::string f = "alpha_" + label + "_" + type;
      const auto it = std::find_if(cs.begin(), cs.end(), [&](const auto& b) { return b.function == f; });
      ASSERT_NE(it, cs.end()) << f;
      EXPECT_EQ(it->name, f + " + 0.02 <= 0");
      EXPECT_DOUBLE_EQ(it->bound, -0.02);
      EXPECT_TRUE(it->upper);
      const stability::MultibladeRoot* r = a.multiblade->find(label, type);
      ASSERT_NE(r, nullptr) << f;
      EXPECT_EQ(*sensitivity::value_of(a, *sensitivity::parse_function(f)), r->real) << f;
      ++stability;
    }
  EXPECT_EQ(
      std::count_if(cs.begin(), cs.end(), [](const auto& b) { return b.function.starts_with("alpha_"); }),
      stability);
  // The least damped of the mode's roots is what alpha_1L reads.
  double worst = -1e300;
  for (const auto& r : a.multiblade->roots)
    if (r.label == "1L") worst = std::max(worst, r.real);
  EXPECT_EQ(*sensitivity::value_of(a, *sensitivity::parse_function("alpha_1L")), worst);
}
