// The sensitivity API around the methods: the function table and its names, evaluate()'s contracts,
// and the whole-analysis finite differences (warm start, tolerance, analysis counts).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

#include "rotoropt/core/errors.hpp"
#include "rotoropt/pipeline/analysis.hpp"
#include "rotoropt/section/design_space.hpp"
#include "rotoropt/sensitivity/design_point.hpp"
#include "rotoropt/sensitivity/finite_difference.hpp"
#include "rotoropt/sensitivity/functions.hpp"
#include "rotoropt/sensitivity/sensitivity.hpp"
#include "test_support.hpp"

namespace {

using namespace rotoropt;

// The box beam with m_ns and t_b free on element 3.
input::CaseInput two_variable_boxbeam() {
  input::CaseInput c = input::read_case(test::source_path("cases/boxbeam.toml"));
  c.design_variables.given = true;
  c.design_variables.variables = {0, 4};
  c.design_variables.elements = {3};
  c.design_variables.elements_given = true;
  c.design_variables.mesh_elements = c.blade.elements;
  c.design_variables.lower = input::default_lower_bounds(c.blade.section);
  c.design_variables.upper = input::default_upper_bounds(c.blade.section);
  return c;
}

const std::vector<std::string> kResponse = {"objective",  "Fx4",          "Fz4",     "theta0",
                                            "shaft_tilt", "autorotation", "omega_1F"};

}  // namespace

TEST(SensitivityFunctions, TableHasTheStableNamesInTheDocumentedOrder) {
  const input::CaseInput c = input::read_case(test::source_path("cases/boxbeam.toml"));
  const pipeline::Problem p = pipeline::make_problem(c);
  const pipeline::Analysis a = pipeline::run(p, section::initial_design(c), {true, true, false});
  const sensitivity::FunctionTable t = sensitivity::function_values(a);
  const std::vector<std::string> head = {"objective",  "Fx4",          "Fy4",     "Fz4",     "Mx4",
                                         "My4",        "Mz4",          "theta0",  "theta1c", "theta1s",
                                         "shaft_tilt", "autorotation", "omega_1L"};
  ASSERT_EQ(t.names.size(), 12u + 12u + 12u);  // 12 response modes, 6 Floquet roots
  EXPECT_TRUE(std::equal(head.begin(), head.end(), t.names.begin()));
  EXPECT_EQ(t.names[24], "alpha_1L");
  EXPECT_EQ(t.names[25], "omega_stab_1L");
  ASSERT_EQ(t.values.size(), 36);
  EXPECT_TRUE(t.values.allFinite());
  EXPECT_EQ(t.values[0], a.hub->objective);
  EXPECT_EQ(t.values[3], a.hub->amplitude_Nb[2]);
  EXPECT_NEAR(t.values[7], a.response->trim.theta0 * 180.0 / std::numbers::pi, 1e-12);
  EXPECT_NEAR(t.values[10], a.response->trim.alpha_s * 180.0 / std::numbers::pi, 1e-12);
  EXPECT_EQ(t.values[11], a.autorotation_ratio);
  EXPECT_EQ(t.values[12], a.blade->basis.omega[0]);
  EXPECT_EQ(t.values[24], a.stability->roots[0].real);
  EXPECT_EQ(t.values[25], a.stability->roots[0].imag);
  EXPECT_EQ(sensitivity::function_names(a, true), t.names);
  // Without the stability stage: the names it would give, predicted from the stability modes.
  const pipeline::Analysis r = pipeline::run(p, section::initial_design(c), {true, false, false});
  EXPECT_EQ(sensitivity::function_names(p, r, true), t.names);
  EXPECT_EQ(sensitivity::function_names(r, false).size(), 24u);
  EXPECT_EQ(sensitivity::function_values(r).names.size(), 24u);
  EXPECT_THROW(sensitivity::function_names(r, true), std::invalid_argument);
  EXPECT_THROW(
      sensitivity::function_values(pipeline::run(p, section::initial_design(c), {false, false, false})),
      std::invalid_argument);
  EXPECT_TRUE(sensitivity::is_stability_function("alpha_1L"));
  EXPECT_TRUE(sensitivity::is_stability_function("omega_stab_2T"));
  EXPECT_FALSE(sensitivity::is_stability_function("omega_1L"));
  EXPECT_FALSE(sensitivity::is_stability_function("objective"));
}

TEST(SensitivityApi, MethodNamesRoundTrip) {
  using sensitivity::Method;
  for (Method m : {Method::direct, Method::adjoint, Method::automatic, Method::fd, Method::fd_central})
    EXPECT_EQ(sensitivity::parse_method(sensitivity::method_name(m)), m);
  EXPECT_EQ(sensitivity::method_name(Method::fd_central), "fd-central");
  EXPECT_EQ(sensitivity::method_name(Method::automatic), "auto");
  EXPECT_THROW(sensitivity::parse_method("adjoints"), std::invalid_argument);
}

// --method auto: the cost model's choice at the two ends (docs/performance.md): few functions over
// many variables go adjoint, many roots over few variables direct; the reason names the estimates.
TEST(SensitivityApi, AutoPicksTheCheaperMethod) {
  using sensitivity::Method;
  std::string why;
  EXPECT_EQ(
      sensitivity::choose_method({"objective", "alpha_1L", "alpha_1F", "alpha_1T", "omega_1L"}, 300, why),
      Method::adjoint);
  EXPECT_NE(why.find("300 variables"), std::string::npos) << why;
  std::vector<std::string> all = {"objective", "theta0"};
  for (const char* r : {"1L", "2L", "1F", "2F", "1T", "2T"})
    all.push_back(std::string("alpha_") + r), all.push_back(std::string("omega_stab_") + r);
  EXPECT_EQ(sensitivity::choose_method(all, 2, why), Method::direct) << why;
}

TEST(SensitivityApi, ContractsAndTimings) {
  const input::CaseInput c = two_variable_boxbeam();
  const pipeline::Problem p = pipeline::make_problem(c);
  const section::DesignSpace space(c, p.section_model);
  sensitivity::SensitivityOptions o;
  o.method = sensitivity::Method::fd;
  o.functions = kResponse;
  EXPECT_THROW(sensitivity::evaluate(p, space, Eigen::VectorXd::Zero(3), o), std::invalid_argument);
  const sensitivity::Sensitivity s = sensitivity::evaluate(p, space, space.x0(), o);
  EXPECT_EQ(s.method, "fd");
  EXPECT_EQ(s.design_variables, (std::vector<std::string>{"m_ns[3]", "t_b[3]"}));
  EXPECT_EQ(s.functions, kResponse);
  EXPECT_EQ(s.gradient.rows(), 7);
  EXPECT_EQ(s.gradient.cols(), 2);
  EXPECT_TRUE(s.gradient.allFinite());
  EXPECT_EQ(s.index_of("theta0"), 3);
  EXPECT_THROW(s.index_of("alpha_1L"), std::out_of_range);
  EXPECT_FALSE(s.analysis.stability);  // no root asked for: no Floquet stage
  EXPECT_EQ(s.analysis.response->tangent.rows(), s.analysis.response->lu.rows());
  ASSERT_GE(s.timing_s.size(), 3u);
  EXPECT_EQ(s.timing_s.front().first, "analysis");
  EXPECT_EQ(s.timing_s[s.timing_s.size() - 2].first, "sensitivity");
  EXPECT_EQ(s.timing_s.back().first, "total");
  for (const auto& stage : s.timing_s) EXPECT_GE(stage.second, 0.0) << stage.first;
  // The baseline, its re-convergence to the finite differences' tolerance, one per variable.
  EXPECT_EQ(s.analyses, 4);

  o.functions = {"objective", "xyz"};
  try {
    sensitivity::evaluate(p, space, space.x0(), o);
    ADD_FAILURE() << "an unknown function was accepted";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_EQ(what.rfind("sensitivity: --functions: unknown function 'xyz' (known: objective, Fx4,", 0), 0u)
        << what;
    EXPECT_NE(what.find("alpha_1L, omega_stab_1L"), std::string::npos) << what;
  }
  o.functions = {"Fx4", "Fx4"};
  EXPECT_THROW(sensitivity::evaluate(p, space, space.x0(), o), InputError);
}

// The warm start changes the path, not the answer: central differences of warm-started analyses
// equal those of analyses from rest, and forward ones agree to their truncation error.
TEST(SensitivityFiniteDifferences, WarmStartedEqualsColdAndForwardAgreesWithCentral) {
  const input::CaseInput c = two_variable_boxbeam();
  const pipeline::Problem p = pipeline::make_problem(c);
  const section::DesignSpace space(c, p.section_model);
  const Eigen::VectorXd x = space.x0();
  const sensitivity::DesignPoint base(p, space, x, false);
  const pipeline::Problem tight = sensitivity::finite_difference_problem(p);
  EXPECT_EQ(tight.settings.tolerance, sensitivity::kFiniteDifferenceTolerance);
  const std::vector<sensitivity::FunctionId> ids = sensitivity::parse_functions(kResponse);
  const auto central = sensitivity::finite_difference_gradient(tight, base, ids, true, 1e-4);
  const auto forward = sensitivity::finite_difference_gradient(tight, base, ids, false, 1e-4);
  EXPECT_EQ(central.analyses, 4);
  EXPECT_EQ(forward.analyses, 3);  // one per variable, and the baseline re-converged
  for (int i = 0; i < space.size(); ++i) {
    const double h = 1e-4 * space.scale()[i];
    Eigen::VectorXd xp = x, xm = x;
    xp[i] += h;
    xm[i] -= h;
    const auto fp =
        sensitivity::function_values(pipeline::run(tight, space.full_design(xp), {true, false, false}));
    const auto fm =
        sensitivity::function_values(pipeline::run(tight, space.full_design(xm), {true, false, false}));
    for (std::size_t k = 0; k < kResponse.size(); ++k) {
      const auto at = [&](const sensitivity::FunctionTable& t) {
        return t.values[std::find(t.names.begin(), t.names.end(), kResponse[k]) - t.names.begin()];
      };
      const Eigen::Index r = static_cast<Eigen::Index>(k);
      const double scale = central.gradient.row(r).cwiseAbs().maxCoeff();
      const double cold = (at(fp) - at(fm)) / ((x[i] + h) - (x[i] - h));
      EXPECT_NEAR(central.gradient(r, i), cold, 1e-6 * scale) << kResponse[k] << " " << space.names()[i];
      EXPECT_NEAR(forward.gradient(r, i), central.gradient(r, i), 2e-2 * scale)
          << kResponse[k] << " " << space.names()[i];
    }
  }
  // I/I_b is linear in the non-structural mass: every difference is exact to round-off.
  EXPECT_NEAR(forward.gradient(5, 0), central.gradient(5, 0), 1e-9 * std::abs(central.gradient(5, 0)));
  // A baseline that already meets the tolerance is not re-converged.
  const sensitivity::DesignPoint tight_base(tight, space, x, false);
  EXPECT_EQ(sensitivity::finite_difference_gradient(tight, tight_base, ids, false, 1e-4).analyses, 2);
  EXPECT_THROW(sensitivity::finite_difference_gradient(tight, base, ids, true, 0.0), std::invalid_argument);
  EXPECT_THROW(sensitivity::finite_difference_gradient(
                   tight, base, sensitivity::parse_functions({"alpha_1L"}), true, 1e-4),
               std::invalid_argument);  // a root, but the baseline ran no Floquet stage
}

// The names of multiblade roots ("alpha_<label>_<type>[n]", as the sweep's columns) parse to the label,
// the type and the harmonic, and print back; anything else after the label stays part of it.
TEST(SensitivityApi, MultibladeRootNamesRoundTrip) {
  const auto id = sensitivity::parse_function("alpha_1L_regressive");
  ASSERT_TRUE(id);
  EXPECT_EQ(id->kind, sensitivity::FunctionKind::root_damping);
  EXPECT_EQ(id->label, "1L");
  EXPECT_EQ(id->multiblade, "regressive");
  EXPECT_EQ(id->component, 0);
  const auto id2 = sensitivity::parse_function("omega_stab_2F_progressive2");
  ASSERT_TRUE(id2);
  EXPECT_EQ(id2->kind, sensitivity::FunctionKind::root_frequency);
  EXPECT_EQ(id2->label, "2F");
  EXPECT_EQ(id2->multiblade, "progressive");
  EXPECT_EQ(id2->component, 2);
  for (const char* n : {"alpha_1L_regressive", "omega_stab_2F_progressive2", "alpha_1L_collective",
                        "alpha_1F_differential", "alpha_lambda0", "alpha_1L"})
    EXPECT_EQ(sensitivity::function_name(*sensitivity::parse_function(n)), n);
  // Not a type, or a harmonic on a type without one: the whole rest is the label.
  EXPECT_EQ(sensitivity::parse_function("alpha_1L_other")->label, "1L_other");
  EXPECT_EQ(sensitivity::parse_function("alpha_1L_collective2")->label, "1L_collective2");
  EXPECT_TRUE(sensitivity::parse_function("alpha_1L_other")->multiblade.empty());
}
