// Any number of stability modes (analysis.stability_modes, 1 … 40) in the Floquet-root sensitivities:
// on the box beam with 4, 6, 8 and 12 stability modes, the adjoint and direct gradients of every root
// (alpha_*, omega_stab_*) agree to round-off, and both agree with fourth-order central differences of
// the whole analysis, f'(x) ≈ [f(−2h) − 8 f(−h) + 8 f(h) − f(2h)] / 12h, on a few variables.
#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <vector>

#include "rotoropt/input/case_input.hpp"
#include "rotoropt/pipeline/analysis.hpp"
#include "rotoropt/section/design_space.hpp"
#include "rotoropt/sensitivity/finite_difference.hpp"
#include "rotoropt/sensitivity/functions.hpp"
#include "rotoropt/sensitivity/sensitivity.hpp"
#include "test_support.hpp"

using namespace rotoropt;

namespace {

bool is_root(const std::string& name) {
  return name.rfind("alpha_", 0) == 0 || name.rfind("omega_stab_", 0) == 0;
}

void check_modes(int modes, const std::vector<int>& fd_variables) {
  input::CaseInput c = input::read_case(test::source_path("cases/boxbeam.toml"));
  c.analysis.stability_modes = modes;
  const pipeline::Problem p = pipeline::make_problem(c);
  const section::DesignSpace space(c, p.section_model);
  const Eigen::VectorXd x = space.x0();
  // The roots' names from the baseline analysis.
  const auto table =
      sensitivity::function_values(pipeline::run(p, space.full_design(x), {true, true, false}));
  std::vector<std::string> roots;
  for (const auto& n : table.names)
    if (is_root(n)) roots.push_back(n);
  ASSERT_EQ(static_cast<int>(roots.size()), 2 * modes);
  sensitivity::SensitivityOptions o;
  o.functions = roots;
  o.method = sensitivity::Method::direct;
  const sensitivity::Sensitivity direct = sensitivity::evaluate(p, space, x, o);
  o.method = sensitivity::Method::adjoint;
  const sensitivity::Sensitivity adjoint = sensitivity::evaluate(p, space, x, o);
  ASSERT_EQ(direct.functions, adjoint.functions);
  double worst = 0.0;
  for (int f = 0; f < direct.gradient.rows(); ++f) {
    const double scale = std::max(direct.gradient.row(f).cwiseAbs().maxCoeff(), 1e-300);
    const double e = (direct.gradient.row(f) - adjoint.gradient.row(f)).cwiseAbs().maxCoeff() / scale;
    EXPECT_LT(e, 1e-8) << direct.functions[f] << ", " << modes << " modes";
    worst = std::max(worst, e);
  }
  // Fourth-order central differences of the whole analysis (converged to the tight tolerance).
  const pipeline::Problem tight = sensitivity::finite_difference_problem(p);
  double worst_fd = 0.0;
  for (int i : fd_variables) {
    const double h = 1e-3 * space.scale()[i];
    std::vector<Eigen::VectorXd> f;
    for (double t : {-2.0, -1.0, 1.0, 2.0}) {
      Eigen::VectorXd xt = x;
      xt[i] += t * h;
      const auto ft =
          sensitivity::function_values(pipeline::run(tight, space.full_design(xt), {true, true, false}));
      Eigen::VectorXd v(roots.size());
      for (std::size_t k = 0; k < roots.size(); ++k)
        v[k] = ft.values[std::find(ft.names.begin(), ft.names.end(), roots[k]) - ft.names.begin()];
      f.push_back(v);
    }
    const Eigen::VectorXd fd = (f[0] - 8.0 * f[1] + 8.0 * f[2] - f[3]) / (12.0 * h);
    for (std::size_t k = 0; k < roots.size(); ++k) {
      const int r = direct.index_of(roots[k]);
      const double scale = std::max(direct.gradient.row(r).cwiseAbs().maxCoeff(), 1e-300);
      const double e = std::abs(direct.gradient(r, i) - fd[k]) / scale;
      EXPECT_LT(e, 1e-5) << roots[k] << " along " << space.names()[i] << ", " << modes << " modes";
      worst_fd = std::max(worst_fd, e);
    }
  }
  std::printf("  %d stability modes: adjoint vs direct %.2e, fourth-order differences %.2e (%zu variables)\n",
              modes, worst, worst_fd, fd_variables.size());
}

}  // namespace

#ifdef ROTOROPT_SANITIZED
TEST(StabilityModes, AdjointDirectAndDifferencesAgree) {
  check_modes(8, {1});
}
#else
TEST(StabilityModes, AdjointDirectAndDifferencesAgree) {
  check_modes(4, {0, 13});
  check_modes(6, {2});
  check_modes(8, {1, 20});
  check_modes(12, {7});
}
#endif
