// The pipeline's API (docs/model.md, "Pipeline"): a Problem built once per case, warm starts from a
// converged state, the contracts at the boundary, and a perturbation model that outlives the
// Analysis it was built from.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <stdexcept>
#include <string>

#include "rotoropt/core/errors.hpp"
#include "rotoropt/input/case_input.hpp"
#include "rotoropt/input/remesh.hpp"
#include "rotoropt/pipeline/analysis.hpp"
#include "rotoropt/section/design.hpp"
#include "rotoropt/stability/floquet.hpp"
#include "test_support.hpp"

using namespace rotoropt;

namespace {

input::CaseInput boxbeam() {
  return input::read_case(test::source_path("cases/boxbeam.toml"));
}

bool has(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

}  // namespace

// The PerturbationModel keeps the base state by value: moving the Analysis away and destroying it
// leaves it valid, and it gives the coefficient matrices of one built from the moved-to Analysis.
TEST(Pipeline, PerturbationModelOutlivesAMovedAnalysis) {
  const auto c = boxbeam();
  auto a = std::make_unique<pipeline::Analysis>(pipeline::run(c, {true, false, false}));
  const stability::PerturbationModel pm(*a->blade, a->mesh, a->structure.modes, *a->response, 6);
  pipeline::Analysis b = std::move(*a);
  a.reset();  // the response pm was built from is gone
  const stability::PerturbationModel ref(*b.blade, b.mesh, b.structure.modes, *b.response, 6);
  for (double psi : {0.3, 2.0, 5.1}) {
    const auto x = pm.at(psi), y = ref.at(psi);
    EXPECT_EQ((x.M - y.M).cwiseAbs().maxCoeff(), 0.0) << psi;
    EXPECT_EQ((x.C - y.C).cwiseAbs().maxCoeff(), 0.0) << psi;
    EXPECT_EQ((x.K - y.K).cwiseAbs().maxCoeff(), 0.0) << psi;
    EXPECT_GT(y.K.cwiseAbs().maxCoeff(), 0.0);
  }
}

// A warm start from the converged baseline (states, controls, factorized tangent) at a slightly
// perturbed design converges in fewer iterations than a cold start and reaches the same solution.
// At the baseline design itself it needs no iteration.
TEST(Pipeline, WarmStartConvergesFasterToTheSameSolution) {
  const auto c = boxbeam();
  const pipeline::Problem p = pipeline::make_problem(c);
  const Eigen::VectorXd D0 = section::initial_design(c);
  const pipeline::Analysis base = pipeline::run(p, D0, {true, false, true});
  const pipeline::WarmStart w = pipeline::warm_start(base);

  const pipeline::Analysis same = pipeline::run(p, D0, {true, false, false}, &w);
  EXPECT_EQ(same.response->iterations, 0);
  EXPECT_EQ(same.response->tangent_factorizations, 0);

  Eigen::VectorXd D1 = D0;
  D1[0] += 1e-3;  // m_ns of the root element, 0.010 → 0.011
  D1[2 * section::kDesignPerElement + 3] *= 1.01;
  const pipeline::Analysis cold = pipeline::run(p, D1, {true, false, false});
  const pipeline::Analysis warm = pipeline::run(p, D1, {true, false, false}, &w);
  std::printf("iterations: cold %d, warm %d (factorizations %d, %d)\n", cold.response->iterations,
              warm.response->iterations, cold.response->tangent_factorizations,
              warm.response->tangent_factorizations);
  EXPECT_LT(warm.response->iterations, cold.response->iterations);
  const double scale = cold.response->nodes.cwiseAbs().maxCoeff();
  EXPECT_LT((warm.response->nodes - cold.response->nodes).cwiseAbs().maxCoeff(), 1e-6 * scale);
  const auto t = warm.response->trim, t0 = cold.response->trim;
  for (auto [x, y] :
       {std::pair{t.theta0, t0.theta0}, std::pair{t.theta1c, t0.theta1c}, std::pair{t.theta1s, t0.theta1s},
        std::pair{t.alpha_s, t0.alpha_s}, std::pair{t.lambda, t0.lambda}})
    EXPECT_NEAR(x, y, 1e-7);
  for (int k = 0; k < 6; ++k)
    EXPECT_NEAR(warm.hub->amplitude_Nb[k] / cold.hub->amplitude_Nb[k], 1.0, 1e-5) << k;
  // The design moved the solution (the warm start did not just return the baseline).
  EXPECT_GT((cold.response->nodes - base.response->nodes).cwiseAbs().maxCoeff(), 1e-4 * scale);
}

// A warm start of the wrong size (another modal basis, or truncated nodes) is refused clearly.
TEST(Pipeline, WarmStartOfTheWrongSizeIsRefused) {
  const auto c = boxbeam();
  const pipeline::Analysis base = pipeline::run(c, {true, false, true});
  const pipeline::WarmStart w = pipeline::warm_start(base);
  auto c8 = c;
  c8.analysis.modes = 8;
  const pipeline::Problem p8 = pipeline::make_problem(c8);
  try {
    pipeline::run(p8, section::initial_design(c8), {true, false, false}, &w);
    ADD_FAILURE() << "a 12-mode warm start accepted by an 8-mode problem";
  } catch (const std::invalid_argument& e) {
    EXPECT_TRUE(has(e.what(), "warm start")) << e.what();
    EXPECT_TRUE(has(e.what(), "8 modes")) << e.what();
  }
  pipeline::WarmStart cut = w;
  cut.nodes.conservativeResize(cut.nodes.rows(), cut.nodes.cols() - 1);
  EXPECT_THROW(
      pipeline::run(pipeline::make_problem(c), section::initial_design(c), {true, false, false}, &cut),
      std::invalid_argument);
  const pipeline::Analysis no_tangent = pipeline::run(c, {true, false, false});
  EXPECT_THROW(pipeline::warm_start(no_tangent), std::invalid_argument);
}

// The design vector must have six entries per element and be finite.
TEST(Pipeline, DesignVectorOfTheWrongSizeIsRefused) {
  const auto c = boxbeam();
  const pipeline::Problem p = pipeline::make_problem(c);
  ASSERT_EQ(p.design_size, section::kDesignPerElement * static_cast<int>(p.mesh.elements.size()));
  try {
    pipeline::run(p, Eigen::VectorXd::Zero(p.design_size - 1), {false, false});
    ADD_FAILURE() << "a short design vector accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_TRUE(has(e.what(), std::to_string(p.design_size - 1) + " entries")) << e.what();
    EXPECT_TRUE(has(e.what(), std::to_string(p.design_size))) << e.what();
  }
  Eigen::VectorXd D = section::initial_design(c);
  D[4] = std::nan("");
  EXPECT_THROW(pipeline::run(p, D, {false, false}), std::invalid_argument);
}

// A mode count the mesh cannot meet is a clear input error naming the key, never filled with fewer
// modes. One element has 2 lag, 2 flap, 2 torsion and 3 axial modes (9 response modes, 6 for
// stability: the count the CLI test AnalyzeSummaryNamesTheResponseModes sees).
TEST(Pipeline, ModeCountTheMeshCannotMeetIsRefused) {
  const auto c = input::with_elements(boxbeam(), 1);
  try {
    pipeline::run(c, {true, false, false});
    ADD_FAILURE() << "12 modes accepted on a one-element mesh";
  } catch (const InputError& e) {
    EXPECT_TRUE(has(e.what(), "analysis.modes = 12")) << e.what();
    EXPECT_TRUE(has(e.what(), "only 9")) << e.what();
  }
  auto c9 = c;
  c9.analysis.modes = 9;
  EXPECT_NO_THROW(pipeline::run(c9, {true, false, false}));
  c9.analysis.stability_modes = 7;
  try {
    pipeline::run(c9, {true, true, false});
    ADD_FAILURE() << "7 stability modes accepted on a one-element mesh";
  } catch (const InputError& e) {
    EXPECT_TRUE(has(e.what(), "analysis.stability_modes = 7")) << e.what();
    EXPECT_TRUE(has(e.what(), "only 6")) << e.what();
  }
}
