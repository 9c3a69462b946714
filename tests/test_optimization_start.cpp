// The optimizer's start (RotorOptimizationOptions::start, docs/optimization.md "Start"): the problem
// stays the case's (J₀, the constraints and the variable scaling from the initial design), only the
// first iterate moves; a start equal to the initial design is the run without one, bit for bit; a bad
// start is an InputError naming the variable.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cmath>
#include <fstream>
#include <iterator>
#include <limits>
#include <string>

#include "rotoropt/core/errors.hpp"
#include "rotoropt/input/case_input.hpp"
#include "rotoropt/optimize/rotor_optimization.hpp"
#include "rotoropt/pipeline/analysis.hpp"
#include "rotoropt/section/design_space.hpp"
#include "test_support.hpp"

using namespace rotoropt;

namespace {

// Box-beam case 3 (stability margins, frequency windows, autorotation) over four variables (m_ns and
// t_h on the two outer elements), three iterations: a problem with every kind of constraint, cheap.
input::CaseInput small_case3() {
  std::ifstream in(test::source_path("cases/boxbeam-case3.toml"), std::ios::binary);
  std::string text{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  const std::string from = "max_iterations = 40";
  text.replace(text.find(from), from.size(), "max_iterations = 3");
  text += "\n[design_variables]\nnames = [\"m_ns\", \"t_h\"]\nelements = [4, 5]\n";
  return input::parse_case(text, "boxbeam-case3-small.toml");
}

optimize::RotorOptimizationOptions options_of(const input::CaseInput& c) {
  optimize::RotorOptimizationOptions o;
  o.max_iterations = c.optimization.max_iterations;
  o.threads = 1;
  return o;
}

struct Stop {};  // thrown by before_minimize: the scaled problem is all a test wants

}  // namespace

TEST(OptimizationStart, StartAtTheInitialDesignIsTheRunWithoutOne) {
  const input::CaseInput c = small_case3();
  const pipeline::Problem problem = pipeline::make_problem(c);
  const section::DesignSpace space(c, problem.section_model);
  ASSERT_EQ(space.size(), 4);
  const optimize::RotorOptimizationResult a = optimize::optimize_rotor(problem, space, options_of(c));
  optimize::RotorOptimizationOptions o = options_of(c);
  o.start = space.x0();
  const optimize::RotorOptimizationResult b = optimize::optimize_rotor(problem, space, o);
  ASSERT_GE(a.history.size(), 2u);
  ASSERT_EQ(a.history.size(), b.history.size());
  for (std::size_t k = 0; k < a.history.size(); ++k) {
    const optimize::IterationLog &p = a.history[k], &q = b.history[k];
    EXPECT_EQ(p.it.x, q.it.x) << k;
    EXPECT_EQ(p.it.f, q.it.f) << k;
    EXPECT_EQ(p.it.max_constraint, q.it.max_constraint) << k;
    EXPECT_EQ(p.objective, q.objective) << k;
    EXPECT_EQ(p.values, q.values) << k;
    EXPECT_EQ(p.analyses, q.analyses) << k;
    EXPECT_EQ(p.sensitivities, q.sensitivities) << k;
  }
  EXPECT_EQ(a.x, b.x);
  EXPECT_EQ(a.values, b.values);
  EXPECT_EQ(a.values0, b.values0);
  EXPECT_EQ(a.nlp.status, b.nlp.status);
  EXPECT_EQ(a.analyses, b.analyses);
  EXPECT_EQ(a.start, a.x0);
  EXPECT_EQ(b.start, space.x0());
}

TEST(OptimizationStart, AnotherStartMovesOnlyTheFirstIterate) {
  const input::CaseInput c = small_case3();
  const pipeline::Problem problem = pipeline::make_problem(c);
  const section::DesignSpace space(c, problem.section_model);
  const Eigen::VectorXd lo = space.lower(), hi = space.upper(), x0 = space.x0();
  // A start away from the initial design: 30 % and 70 % of each variable's range, alternately.
  Eigen::VectorXd start(space.size());
  for (Eigen::Index j = 0; j < start.size(); ++j) start[j] = lo[j] + (j % 2 ? 0.7 : 0.3) * (hi[j] - lo[j]);
  ASSERT_NE(start, x0);
  // J at both designs and the first constraint's function (alpha_1L) at the initial design, from
  // analyses here.
  const pipeline::Analysis a0 = pipeline::run(problem, space.full_design(x0), {true, true, false});
  const pipeline::Analysis as = pipeline::run(problem, space.full_design(start), {true, true, false});
  const double J0 = a0.hub->objective, Js = as.hub->objective;
  for (const bool given : {false, true}) {
    optimize::RotorOptimizationOptions o = options_of(c);
    if (given) o.start = start;
    bool checked = false;
    o.before_minimize = [&](const optimize::Problem& p) {
      Eigen::VectorXd scaled(space.size()), scaled0(space.size());
      for (Eigen::Index j = 0; j < start.size(); ++j) {
        scaled[j] = (start[j] - lo[j]) / (hi[j] - lo[j]);
        scaled0[j] = (x0[j] - lo[j]) / (hi[j] - lo[j]);
      }
      EXPECT_EQ(p.x0, given ? scaled : scaled0);
      // J₀ is the initial design's: J/J₀ is 1 there and J(start)/J₀ at the start, either way.
      const optimize::Evaluation e0 = p.evaluate(scaled0, false), es = p.evaluate(scaled, false);
      ASSERT_TRUE(e0.ok && es.ok);
      EXPECT_NEAR(e0.f, 1.0, 1e-12);
      EXPECT_NEAR(es.f, Js / J0, 1e-12 * Js / J0);
      // The stability constraint (alpha_1L + 0.02 <= 0, scale 0.01) at the initial design.
      EXPECT_NEAR(e0.g[0], (a0.stability->find("1L")->real + 0.02) / 0.01 + optimize::kInnerMargin, 1e-9);
      checked = true;
      throw Stop{};
    };
    try {
      optimize::optimize_rotor(problem, space, o);
    } catch (const Stop&) {
    }
    EXPECT_TRUE(checked);
  }
  // One iteration from the start: the first iterate is the start, its J is J(start), and the result
  // reports the start; J₀ (values0) and the constraints (names, bounds, scales) stay the initial design's.
  optimize::RotorOptimizationOptions o = options_of(c);
  o.max_iterations = 1;
  o.start = start;
  const optimize::RotorOptimizationResult r = optimize::optimize_rotor(problem, space, o);
  optimize::RotorOptimizationOptions o0 = options_of(c);
  o0.max_iterations = 1;
  const optimize::RotorOptimizationResult r0 = optimize::optimize_rotor(problem, space, o0);
  ASSERT_FALSE(r.history.empty());
  EXPECT_NEAR(r.history.front().objective, Js, 1e-12 * Js);
  EXPECT_EQ(r.start, start);
  EXPECT_EQ(r.x0, x0);
  EXPECT_EQ(r.values0, r0.values0);
  ASSERT_EQ(r.constraints.size(), r0.constraints.size());
  for (std::size_t i = 0; i < r.constraints.size(); ++i) {
    EXPECT_EQ(r.constraints[i].name, r0.constraints[i].name);
    EXPECT_EQ(r.constraints[i].bound, r0.constraints[i].bound);
    EXPECT_EQ(r.constraints[i].scale, r0.constraints[i].scale);
  }
}

TEST(OptimizationStart, ABadStartIsAnInputErrorNamingTheVariable) {
  const input::CaseInput c = small_case3();
  const pipeline::Problem problem = pipeline::make_problem(c);
  const section::DesignSpace space(c, problem.section_model);
  const Eigen::VectorXd x0 = space.x0(), hi = space.upper();
  auto message = [&](const Eigen::VectorXd& start) -> std::string {
    optimize::RotorOptimizationOptions o = options_of(c);
    o.start = start;
    o.on_ready = [] { ADD_FAILURE() << "a bad start reached the optimizer"; };
    try {
      optimize::optimize_rotor(problem, space, o);
    } catch (const InputError& e) {
      return e.what();
    }
    return "no InputError";
  };
  EXPECT_EQ(message(Eigen::VectorXd::Zero(3)),
            "start: expected 4 values (one per free design variable), got 3");
  Eigen::VectorXd out = x0;
  out[3] = hi[3] * 1.5;
  const std::string m = message(out);
  EXPECT_EQ(m.rfind("start: " + space.names()[3] + " = ", 0), 0u) << m;
  EXPECT_NE(m.find("outside its bounds"), std::string::npos) << m;
  Eigen::VectorXd nan = x0;
  nan[1] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(message(nan), "start: " + space.names()[1] + ": expected a finite number, got nan");
}
