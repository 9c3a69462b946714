// The optimizer layer (optimize/nlp.hpp) on classical constrained problems with published optima:
// Rosen–Suzuki (Hock–Schittkowski problem 43) and Hock–Schittkowski problems 21, 35 and 76 (Hock &
// Schittkowski, Test Examples for Nonlinear Programming Codes, 1981), by each of SLSQP, CCSAQ and
// IPOPT; the back-off at points that cannot be evaluated; the cache.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cmath>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "rotoropt/optimize/nlp.hpp"

using namespace rotoropt;
using optimize::Algorithm;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

struct Classical {
  std::string name;
  optimize::Problem problem;
  Eigen::VectorXd x_star;
  double f_star;
};

// f, g and exact gradients from the closed forms.
using Fn = std::function<void(const Eigen::VectorXd&, double&, Eigen::VectorXd&, Eigen::VectorXd&,
                              Eigen::MatrixXd&)>;
optimize::Problem make(Eigen::VectorXd x0, Eigen::VectorXd lo, Eigen::VectorXd hi, int m, Fn fn) {
  optimize::Problem p;
  p.x0 = std::move(x0), p.lower = std::move(lo), p.upper = std::move(hi), p.constraints = m;
  p.evaluate = [fn, m](const Eigen::VectorXd& x, bool gradients) {
    optimize::Evaluation e;
    e.g.resize(m), e.df.resize(x.size()), e.dg.resize(m, x.size());
    fn(x, e.f, e.g, e.df, e.dg);
    if (!gradients) e.df.resize(0), e.dg.resize(0, 0);
    return e;
  };
  return p;
}

Eigen::VectorXd vec(std::initializer_list<double> v) {
  Eigen::VectorXd x(static_cast<Eigen::Index>(v.size()));
  int k = 0;
  for (double a : v) x[k++] = a;
  return x;
}

Classical rosen_suzuki() {  // HS 43: x* = (0, 1, 2, −1), f* = −44
  auto fn = [](const Eigen::VectorXd& x, double& f, Eigen::VectorXd& g, Eigen::VectorXd& df,
               Eigen::MatrixXd& dg) {
    f = x[0] * x[0] + x[1] * x[1] + 2 * x[2] * x[2] + x[3] * x[3] - 5 * x[0] - 5 * x[1] - 21 * x[2] +
        7 * x[3];
    df << 2 * x[0] - 5, 2 * x[1] - 5, 4 * x[2] - 21, 2 * x[3] + 7;
    g[0] = x.squaredNorm() + x[0] - x[1] + x[2] - x[3] - 8;
    g[1] = x[0] * x[0] + 2 * x[1] * x[1] + x[2] * x[2] + 2 * x[3] * x[3] - x[0] - x[3] - 10;
    g[2] = 2 * x[0] * x[0] + x[1] * x[1] + x[2] * x[2] + 2 * x[0] - x[1] - x[3] - 5;
    dg.row(0) << 2 * x[0] + 1, 2 * x[1] - 1, 2 * x[2] + 1, 2 * x[3] - 1;
    dg.row(1) << 2 * x[0] - 1, 4 * x[1], 2 * x[2], 4 * x[3] - 1;
    dg.row(2) << 4 * x[0] + 2, 2 * x[1] - 1, 2 * x[2], -1;
  };
  const Eigen::VectorXd inf = Eigen::VectorXd::Constant(4, kInf);
  return {"Rosen-Suzuki (HS43)", make(Eigen::VectorXd::Zero(4), -inf, inf, 3, fn), vec({0, 1, 2, -1}), -44.0};
}

Classical hs21() {  // x* = (2, 0), f* = −99.96
  auto fn = [](const Eigen::VectorXd& x, double& f, Eigen::VectorXd& g, Eigen::VectorXd& df,
               Eigen::MatrixXd& dg) {
    f = 0.01 * x[0] * x[0] + x[1] * x[1] - 100;
    df << 0.02 * x[0], 2 * x[1];
    g[0] = 10 - 10 * x[0] + x[1];  // 10 x1 − x2 ≥ 10
    dg.row(0) << -10, 1;
  };
  // The published start (−1, −1) lies outside the bounds; its projection onto them.
  return {"HS21", make(vec({2, -1}), vec({2, -50}), vec({50, 50}), 1, fn), vec({2, 0}), -99.96};
}

Classical hs35() {  // x* = (4/3, 7/9, 4/9), f* = 1/9
  auto fn = [](const Eigen::VectorXd& x, double& f, Eigen::VectorXd& g, Eigen::VectorXd& df,
               Eigen::MatrixXd& dg) {
    f = 9 - 8 * x[0] - 6 * x[1] - 4 * x[2] + 2 * x[0] * x[0] + 2 * x[1] * x[1] + x[2] * x[2] +
        2 * x[0] * x[1] + 2 * x[0] * x[2];
    df << -8 + 4 * x[0] + 2 * x[1] + 2 * x[2], -6 + 4 * x[1] + 2 * x[0], -4 + 2 * x[2] + 2 * x[0];
    g[0] = x[0] + x[1] + 2 * x[2] - 3;
    dg.row(0) << 1, 1, 2;
  };
  return {"HS35",
          make(Eigen::VectorXd::Constant(3, 0.5), Eigen::VectorXd::Zero(3),
               Eigen::VectorXd::Constant(3, kInf), 1, fn),
          vec({4.0 / 3, 7.0 / 9, 4.0 / 9}), 1.0 / 9};
}

Classical hs76() {  // x* = (3/11, 23/11, 0, 6/11), f* = −4.681818181...
  auto fn = [](const Eigen::VectorXd& x, double& f, Eigen::VectorXd& g, Eigen::VectorXd& df,
               Eigen::MatrixXd& dg) {
    f = x[0] * x[0] + 0.5 * x[1] * x[1] + x[2] * x[2] + 0.5 * x[3] * x[3] - x[0] * x[2] + x[2] * x[3] - x[0] -
        3 * x[1] + x[2] - x[3];
    df << 2 * x[0] - x[2] - 1, x[1] - 3, 2 * x[2] - x[0] + x[3] + 1, x[3] + x[2] - 1;
    g[0] = x[0] + 2 * x[1] + x[2] + x[3] - 5;
    g[1] = 3 * x[0] + x[1] + 2 * x[2] - x[3] - 4;
    g[2] = 1.5 - x[1] - 4 * x[2];
    dg.row(0) << 1, 2, 1, 1;
    dg.row(1) << 3, 1, 2, -1;
    dg.row(2) << 0, -1, -4, 0;
  };
  return {"HS76",
          make(Eigen::VectorXd::Constant(4, 0.5), Eigen::VectorXd::Zero(4),
               Eigen::VectorXd::Constant(4, kInf), 3, fn),
          vec({3.0 / 11, 23.0 / 11, 0.0, 6.0 / 11}), -51.5 / 11};
}

void expect_solves(Algorithm a, const Classical& c) {
  optimize::Settings s;
  s.algorithm = a;
  s.max_iterations = 200;
  s.ftol_rel = 1e-10, s.ftol_abs = 1e-12;
  const optimize::Result r = optimize::minimize(c.problem, s);
  const std::string what = c.name + " by " + optimize::algorithm_name(a) + ": " + r.message;
  EXPECT_EQ(r.status, optimize::Status::converged) << what;
  EXPECT_NEAR(r.f, c.f_star, 1e-5 * std::max(1.0, std::abs(c.f_star))) << what;
  EXPECT_LT((r.x - c.x_star).cwiseAbs().maxCoeff(), 1e-3) << what << "\n x = " << r.x.transpose();
  EXPECT_LE(r.g.maxCoeff(), 1e-6) << what;
  std::printf("%-20s %-6s f = %.8f (published %.8f), %d iterations, %d evaluations\n", c.name.c_str(),
              optimize::algorithm_name(a).c_str(), r.f, c.f_star, r.iterations, r.evaluations);
}

}  // namespace

TEST(Optimizers, SlsqpSolvesTheClassicalProblems) {
  for (const Classical& c : {rosen_suzuki(), hs21(), hs35(), hs76()}) expect_solves(Algorithm::slsqp, c);
}

TEST(Optimizers, CcsaqSolvesTheClassicalProblems) {
  for (const Classical& c : {rosen_suzuki(), hs21(), hs35(), hs76()}) expect_solves(Algorithm::ccsaq, c);
}

TEST(Optimizers, IpoptSolvesTheClassicalProblems) {
  for (const Classical& c : {rosen_suzuki(), hs21(), hs35(), hs76()}) expect_solves(Algorithm::ipopt, c);
}

// Points of HS35 with x1 + x2 > 2.4 cannot be evaluated (as an analysis without trim); the optimum
// (x1 + x2 = 19/9) lies inside. SLSQP's first step lands beyond: it backs off and still reaches the
// optimum; the log names each failure. (CCSAQ does not step there from this start; with the wall at
// 2.2, near the optimum, its conservative steps stall against it: docs/optimization.md.)
TEST(Optimizers, BackOffFromPointsThatCannotBeEvaluated) {
  for (Algorithm a : {Algorithm::slsqp, Algorithm::ccsaq, Algorithm::ipopt}) {
    Classical c = hs35();
    c.problem.x0 = vec({0.1, 0.1, 0.1});
    const auto inner = c.problem.evaluate;
    int failed = 0;
    c.problem.evaluate = [inner, &failed](const Eigen::VectorXd& x, bool gradients) {
      if (x[0] + x[1] > 2.4) {
        ++failed;
        optimize::Evaluation e;
        e.ok = false, e.failure = "no trim";
        return e;
      }
      return inner(x, gradients);
    };
    optimize::Settings s;
    s.algorithm = a;
    s.max_iterations = 200;
    s.ftol_rel = 1e-10, s.ftol_abs = 1e-12;
    int messages = 0;
    s.on_message = [&messages](const std::string& m) {
      messages += m.find("backs off") != std::string::npos;
    };
    const optimize::Result r = optimize::minimize(c.problem, s);
    EXPECT_EQ(r.status, optimize::Status::converged) << optimize::algorithm_name(a) << ": " << r.message;
    EXPECT_NEAR(r.f, c.f_star, 1e-5) << optimize::algorithm_name(a) << ": " << r.message << ", "
                                     << r.iterations << " iterations, x = " << r.x.transpose();
    EXPECT_EQ(r.failed_evaluations, messages) << optimize::algorithm_name(a);
    if (a == Algorithm::slsqp) {
      EXPECT_GT(r.failed_evaluations, 0);
    }
    std::printf("%s: %d failed evaluations\n", optimize::algorithm_name(a).c_str(), r.failed_evaluations);
  }
}

// Values and gradients at one point cost one evaluation; the log has one line per iteration.
TEST(Optimizers, OneEvaluationPerPointAndAnIterationLog) {
  Classical c = rosen_suzuki();
  const auto inner = c.problem.evaluate;
  int calls = 0;
  c.problem.evaluate = [inner, &calls](const Eigen::VectorXd& x, bool gradients) {
    ++calls;
    return inner(x, gradients);
  };
  optimize::Settings s;
  int lines = 0;
  s.on_iteration = [&lines](const optimize::Iteration& it) {
    EXPECT_EQ(it.iteration, lines);
    ++lines;
  };
  const optimize::Result r = optimize::minimize(c.problem, s);
  // Each call is a new point, or the gradients of a point evaluated before without them.
  EXPECT_LE(calls, r.evaluations + r.gradient_evaluations);
  EXPECT_LT(r.evaluations, calls + 1);
  EXPECT_EQ(lines, r.iterations + 1);
}

// The final restoration: SLSQP ends Rosen–Suzuki a hair outside an active constraint (about 4e-5);
// the restoration steps bring the reported point within the tolerance, each a log line of its own, and
// the reported point is the lowest f of every point evaluated within the tolerance.
TEST(Optimizers, RestorationReportsAPointWithinTheTolerance) {
  for (Algorithm a : {Algorithm::slsqp, Algorithm::ccsaq, Algorithm::ipopt}) {
    Classical c = rosen_suzuki();
    std::vector<std::pair<double, double>> seen;  // (f, max g) of every point evaluated
    const auto inner = c.problem.evaluate;
    c.problem.evaluate = [inner, &seen](const Eigen::VectorXd& x, bool gradients) {
      optimize::Evaluation e = inner(x, gradients);
      if (e.ok) seen.emplace_back(e.f, e.g.maxCoeff());
      return e;
    };
    optimize::Settings s;
    s.algorithm = a;
    s.restoration_steps = 4;
    int lines = 0, restoration_lines = 0;
    s.on_iteration = [&](const optimize::Iteration& it) {
      ++lines;
      restoration_lines += it.phase == "restoration";
    };
    const optimize::Result r = optimize::minimize(c.problem, s);
    const std::string name = optimize::algorithm_name(a);
    EXPECT_TRUE(r.feasible) << name << ": " << r.kept_reason;
    EXPECT_LE(r.g.maxCoeff(), s.feasibility) << name;
    EXPECT_EQ(restoration_lines, r.restoration_iterations) << name;
    EXPECT_EQ(lines, r.iterations + 1 + r.restoration_iterations + (r.kept_phase == "kept")) << name;
    double best = std::numeric_limits<double>::infinity();
    for (const auto& [f, g] : seen)
      if (g <= s.feasibility) best = std::min(best, f);
    EXPECT_EQ(r.f, best) << name;
    EXPECT_NEAR(r.f, c.f_star, 1e-3 * std::abs(c.f_star)) << name;
  }
}

TEST(Optimizers, IterationLimitIsReported) {
  optimize::Settings s;
  s.max_iterations = 2;
  for (Algorithm a : {Algorithm::slsqp, Algorithm::ipopt}) {
    s.algorithm = a;
    const optimize::Result r = optimize::minimize(rosen_suzuki().problem, s);
    EXPECT_EQ(r.status, optimize::Status::iteration_limit)
        << optimize::algorithm_name(a) << ": " << r.message;
  }
}

TEST(Optimizers, BadProblemsAreRefused) {
  optimize::Problem p = rosen_suzuki().problem;
  p.x0[0] = kInf;
  EXPECT_THROW(optimize::minimize(p, {}), std::invalid_argument);
  EXPECT_THROW(optimize::parse_algorithm("conmin"), std::invalid_argument);
}
