// The adjoint method's pieces against the direct method (docs/sensitivity.md "Adjoint"): each adjoint,
// contracted with the direct method's per-variable derivatives (model_adjoint.hpp: contract), must give the
// direct gradient. The whole adjoint gradient against fourth-order central differences is in
// test_direct_sensitivity.cpp, beside the direct method's.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cstdio>
#include <string>
#include <vector>

#include "rotoropt/input/case_input.hpp"
#include "rotoropt/pipeline/analysis.hpp"
#include "rotoropt/section/design.hpp"
#include "rotoropt/sensitivity/adjoint.hpp"
#include "rotoropt/sensitivity/direct.hpp"
#include "rotoropt/sensitivity/functions.hpp"
#include "rotoropt/sensitivity/residual_sensitivity.hpp"
#include "test_support.hpp"

using namespace rotoropt;

namespace {

// Worst |adjoint − direct| relative to each function's largest direct entry.
double response_adjoint_error(input::CaseInput c, const std::vector<std::string>& functions) {
  const pipeline::Problem problem = pipeline::make_problem(c);
  const Eigen::VectorXd D = section::initial_design(c);
  pipeline::Options opt;
  opt.stability = false;
  const pipeline::Analysis a = pipeline::run(problem, D, opt);
  std::vector<int> vars;
  for (int j = 0; j < D.size(); ++j) vars.push_back(j);
  std::vector<std::pair<std::string, double>> timing;
  const Eigen::MatrixXd direct = sensitivity::direct_gradient(problem, a, vars, functions, timing);
  const std::vector<sensitivity::BladeModelAdjoint> adj =
      sensitivity::detail::response_model_adjoints(problem, a, functions);
  const sensitivity::BladeModelSensitivity bs =
      sensitivity::blade_model_sensitivity(a.mesh, a.section_model, a.design, a.structure, *a.blade, vars);
  double worst = 0.0;
  for (std::size_t f = 0; f < functions.size(); ++f) {
    const double ref = std::max(direct.row(f).cwiseAbs().maxCoeff(), 1e-300);
    double fw = 0.0;
    for (std::size_t c = 0; c < vars.size(); ++c)
      fw =
          std::max(fw, std::abs(sensitivity::contract(adj[f], bs, static_cast<int>(c)) - direct(f, c)) / ref);
    std::printf("  %-10s %.2e (largest %.3e)\n", functions[f].c_str(), fw, ref);
    worst = std::max(worst, fw);
  }
  return worst;
}

const std::vector<std::string> kResponseFunctions = {
    "objective", "Fx4", "Fy4", "Fz4", "Mx4", "My4", "Mz4", "theta0", "theta1c", "theta1s", "shaft_tilt"};

}  // namespace

TEST(AdjointSensitivity, ResponseModelAdjointEqualsDirectGeneric) {
  EXPECT_LT(
      response_adjoint_error(input::read_case(test::source_path("cases/generic.toml")), kResponseFunctions),
      1e-9);
}

TEST(AdjointSensitivity, ResponseModelAdjointEqualsDirectBoxBeam) {
  EXPECT_LT(
      response_adjoint_error(input::read_case(test::source_path("cases/boxbeam.toml")), kResponseFunctions),
      1e-9);
}

TEST(AdjointSensitivity, ResponseModelAdjointEqualsDirectArticulated) {
  EXPECT_LT(response_adjoint_error(test::articulated_case(), kResponseFunctions), 1e-9);
}

namespace {

// Worst |adjoint − direct| of the whole gradients, relative to each function's largest direct entry.
double adjoint_against_direct(const input::CaseInput& c, const Eigen::VectorXd& D, bool stability,
                              std::vector<std::string> functions = {}) {
  const pipeline::Problem problem = pipeline::make_problem(c);
  pipeline::Options opt;
  opt.stability = stability;
  const pipeline::Analysis a = pipeline::run(problem, D, opt);
  if (functions.empty()) functions = sensitivity::function_names(a, stability);
  std::vector<int> vars;
  for (int j = 0; j < D.size(); ++j) vars.push_back(j);
  std::vector<std::pair<std::string, double>> timing;
  const Eigen::MatrixXd direct = sensitivity::direct_gradient(problem, a, vars, functions, timing);
  const Eigen::MatrixXd adjoint = sensitivity::adjoint_gradient(problem, a, vars, functions, timing);
  double worst = 0.0;
  for (std::size_t f = 0; f < functions.size(); ++f) {
    const double ref = std::max(direct.row(f).cwiseAbs().maxCoeff(), 1e-300);
    const double e = (adjoint.row(f) - direct.row(f)).cwiseAbs().maxCoeff() / ref;
    if (e > 1e-10) std::printf("  %-14s %.2e (largest %.3e)\n", functions[f].c_str(), e, ref);
    worst = std::max(worst, e);
  }
  std::printf("  worst over %zu functions, %zu variables: %.2e\n", functions.size(), vars.size(), worst);
  return worst;
}

}  // namespace

TEST(AdjointSensitivity, ResponseAndStructureFunctionsEqualDirect) {
  const auto c = input::read_case(test::source_path("cases/generic.toml"));
  EXPECT_LT(adjoint_against_direct(c, section::initial_design(c), false), 1e-9);
  const auto b = input::read_case(test::source_path("cases/boxbeam.toml"));
  EXPECT_LT(adjoint_against_direct(b, section::initial_design(b), false), 1e-9);
  const auto r = test::articulated_case();
  EXPECT_LT(adjoint_against_direct(r, section::initial_design(r), false), 1e-9);
}
