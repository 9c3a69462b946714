// [blade.property_factors]: the built blade's section over the design's (docs/input.md, docs/model.md §8).
// A factor multiplies a constant of the section stage, so a factored case equals, in closed form, the
// design with that property scaled (generic: EIy_scale; box beam: the box dimension with the design's
// baseline spar kept); all-ones factors are the case without them bit for bit; the design
// sensitivities of a factored case pass the central-difference check; bad factors are one line.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "gradient_checker.hpp"
#include "rotoropt/core/errors.hpp"
#include "rotoropt/input/case_input.hpp"
#include "rotoropt/input/remesh.hpp"
#include "rotoropt/pipeline/analysis.hpp"
#include "rotoropt/section/design.hpp"
#include "rotoropt/section/design_space.hpp"
#include "rotoropt/sensitivity/finite_difference.hpp"
#include "rotoropt/sensitivity/functions.hpp"
#include "rotoropt/sensitivity/sensitivity.hpp"
#include "test_support.hpp"

namespace {

using namespace rotoropt;

std::string case_text(const std::string& rel) {
  std::ifstream in(test::source_path(rel));
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// `text` with the line starting with `key =` replaced by `key = value`.
std::string with_line(std::string text, const std::string& key, const std::string& value) {
  const std::size_t at = text.find("\n" + key + " =");
  if (at == std::string::npos) throw std::runtime_error("no line " + key);
  const std::size_t end = text.find('\n', at + 1);
  return text.replace(at + 1, end - at - 1, key + " = " + value);
}

std::string repr(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

sensitivity::FunctionTable analyze(const std::string& text, const std::string& name) {
  const input::CaseInput c = input::parse_case(text, name);
  const pipeline::Problem p = pipeline::make_problem(c);
  return sensitivity::function_values(pipeline::run(p, section::initial_design(c), {true, true, false}));
}

void expect_same(const sensitivity::FunctionTable& a, const sensitivity::FunctionTable& b, double rel) {
  ASSERT_EQ(a.names, b.names);
  for (Eigen::Index i = 0; i < a.values.size(); ++i) {
    if (rel == 0.0)
      EXPECT_EQ(a.values[i], b.values[i]) << a.names[i];
    else
      EXPECT_NEAR(a.values[i], b.values[i], rel * std::max(1.0, std::abs(b.values[i]))) << a.names[i];
  }
}

std::string input_error(const std::string& text) {
  try {
    input::parse_case(text, "f.toml");
  } catch (const InputError& e) {
    return e.what();
  }
  return "(accepted)";
}

}  // namespace

// EIy factor f on element e is EIy^0 (EIy_scale_e f), Eq. (19) of the generic section: the design with
// EIy_scale_e × f gives the same section, hence the same analysis.
TEST(PropertyFactors, GenericEIyFactorIsTheScaledDesign) {
  const std::string base =
      with_line(case_text("cases/generic.toml"), "EIy_scale", "[1.0, 0.9, 1.2, 1.0, 0.8]");
  const std::vector<double> scale = {1.0, 0.9, 1.2, 1.0, 0.8}, factor = {1.1, 1.1, 0.95, 1.0, 1.3};
  std::string scaled = "[";
  for (int e = 0; e < 5; ++e) scaled += (e ? ", " : "") + repr(scale[e] * factor[e]);
  const sensitivity::FunctionTable by_factor =
      analyze(base + "\n[blade.property_factors]\nEIy = [1.1, 1.1, 0.95, 1.0, 1.3]\n", "factor.toml");
  const sensitivity::FunctionTable by_design =
      analyze(with_line(base, "EIy_scale", scaled + "]"), "design.toml");
  expect_same(by_factor, by_design, 1e-12);
  // The factors move the analysis (else the equality says nothing).
  const sensitivity::FunctionTable nominal = analyze(base, "nominal.toml");
  EXPECT_GT(std::abs(by_factor.values[0] / nominal.values[0] - 1.0), 1e-4);
}

// A box dimension's factor multiplies the design's dimension before Eq. (16-18); m0 and I_b stay the
// design's, so the reference is the design with t_h × f and the baseline spar of the original design.
TEST(PropertyFactors, BoxBeamWallFactorIsTheThickerWall) {
  const std::string base = case_text("cases/boxbeam-case3.toml");
  const sensitivity::FunctionTable by_factor =
      analyze(base + "\n[blade.property_factors]\nt_h = [1.1, 1.0, 0.9, 1.05, 1.2]\n", "factor.toml");
  // fmt, not a chain of operator+ on literals (GCC 12's -Wrestrict false positive there).
  std::string design = with_line(base, "t_h",
                                 fmt::format("[{}, 0.3, {}, {}, {}]", repr(0.3 * 1.1), repr(0.3 * 0.9),
                                             repr(0.3 * 1.05), repr(0.3 * 1.2)));
  design = with_line(design, "radius",
                     "193.0\nbaseline_b_s = 3.0\nbaseline_h_s = 1.2\nbaseline_t_b = 0.3\nbaseline_t_h = 0.3");
  const sensitivity::FunctionTable by_design = analyze(design, "design.toml");
  expect_same(by_factor, by_design, 1e-12);
  const sensitivity::FunctionTable nominal = analyze(base, "nominal.toml");
  EXPECT_GT(std::abs(by_factor.values[0] / nominal.values[0] - 1.0), 1e-4);
  // A mass factor scales the structural mass of the box and leaves I_b alone: the autorotational
  // inertia of a blade with no tuning mass would scale with it exactly; here m_ns = 0.01 is added.
  const sensitivity::FunctionTable heavier =
      analyze(base + "\n[blade.property_factors]\nmass = 1.1\n", "m.toml");
  const input::CaseInput c = input::parse_case(base, "nominal.toml");
  const section::SectionModel model = section::make_section_model(c);
  const auto sections = section::element_sections<double>(model, section::initial_design(c));
  const double m_s = sections[0].mass - 0.01;  // structural mass of element 1 (all elements equal)
  const int ar = [&] {
    for (std::size_t i = 0; i < nominal.names.size(); ++i)
      if (nominal.names[i] == "autorotation") return static_cast<int>(i);
    return -1;
  }();
  ASSERT_GE(ar, 0);
  EXPECT_NEAR(heavier.values[ar] / nominal.values[ar], (1.1 * m_s + 0.01) / (m_s + 0.01), 1e-12);
}

// Factors of 1 are the case without the table, bit for bit.
TEST(PropertyFactors, AllOnesIsBitIdenticalToNoTable) {
  const std::string box = case_text("cases/boxbeam-case3.toml");
  expect_same(
      analyze(box + "\n[blade.property_factors]\nmass = 1\nEIy = 1.0\nEIz = [1, 1, 1, 1, 1]\nGJ = 1.0\n"
                    "b_s = 1.0\nh_s = 1.0\nt_b = 1.0\nt_h = 1.0\n",
              "ones.toml"),
      analyze(box, "none.toml"), 0.0);
  const std::string generic = case_text("cases/generic.toml");
  expect_same(analyze(generic + "\n[blade.property_factors]\nmass = 1.0\nEIy = 1.0\nEIz = 1.0\nGJ = 1.0\n",
                      "ones.toml"),
              analyze(generic, "none.toml"), 0.0);
}

// The design derivatives of a factored box beam (factors on every property) against the central
// differences of whole analyses, for the paper's constraint functions.
TEST(PropertyFactors, SensitivityOfAFactoredCasePassesTheCentralDifferenceCheck) {
  std::string text = case_text("cases/boxbeam.toml");
  text +=
      "\n[blade.property_factors]\nmass = [1.02, 0.97, 1.0, 1.05, 0.99]\nEIy = 1.04\nEIz = 0.96\n"
      "GJ = [1.03, 1.0, 0.98, 1.0, 1.01]\nb_s = 1.01\nh_s = 0.99\nt_b = [1.02, 1.0, 1.0, 0.97, 1.0]\n"
      "t_h = 1.03\n"
      "[design_variables]\nnames = [\"m_ns\", \"t_b\", \"t_h\"]\nelements = [3]\n";
  const input::CaseInput c = input::parse_case(text, "factored.toml");
  const pipeline::Problem p = pipeline::make_problem(c);
  const section::DesignSpace space(c, p.section_model);
  const std::vector<std::string> functions = {"objective", "Fz4",      "theta0",   "autorotation",
                                              "omega_1L",  "omega_1F", "alpha_1L", "alpha_1T"};
  sensitivity::SensitivityOptions o;
  o.method = sensitivity::Method::direct;
  o.functions = functions;
  const sensitivity::Sensitivity s = sensitivity::evaluate(p, space, space.x0(), o);
  o.method = sensitivity::Method::adjoint;
  const sensitivity::Sensitivity adj = sensitivity::evaluate(p, space, space.x0(), o);
  EXPECT_LT((adj.gradient - s.gradient).cwiseAbs().maxCoeff(), 1e-9 * s.gradient.cwiseAbs().maxCoeff());
  const pipeline::Problem tight = sensitivity::finite_difference_problem(p);
  const auto f = [&](const Eigen::VectorXd& x) {
    const sensitivity::FunctionTable t =
        sensitivity::function_values(pipeline::run(tight, space.full_design(x), {true, true, false}));
    Eigen::VectorXd out(static_cast<Eigen::Index>(functions.size()));
    for (std::size_t k = 0; k < functions.size(); ++k)
      for (std::size_t i = 0; i < t.names.size(); ++i)
        if (t.names[i] == functions[k])
          out[static_cast<Eigen::Index>(k)] = t.values[static_cast<Eigen::Index>(i)];
    return out;
  };
  sensitivity::GradientCheckOptions options;
  options.tolerance = 1e-4;
  options.variable_names = space.names();
  EXPECT_GRADIENT_MATCHES_WITH(f, space.x0(), space.scale(), s.gradient, options);
}

TEST(PropertyFactors, ReachTheSectionModelAndFollowARemesh) {
  const std::string text = case_text("cases/boxbeam.toml") +
                           "\n[blade.property_factors]\nEIy = 1.1\nb_s = [1.0, 1.0, 1.2, 1.0, 1.0]\n";
  const input::CaseInput c = input::parse_case(text, "f.toml");
  const section::SectionModel m = section::make_section_model(c);
  ASSERT_EQ(m.factors.size(), 5u);
  EXPECT_EQ(m.factors[0].EIy, 1.1);
  EXPECT_EQ(m.factors[2].b_s, 1.2);
  EXPECT_EQ(m.factors[2].mass, 1.0);
  EXPECT_TRUE(section::as_designed(m).factors.empty());
  // A uniform factor follows --elements; one per element cannot.
  const input::CaseInput uniform = input::with_elements(
      input::parse_case(case_text("cases/boxbeam.toml") + "\n[blade.property_factors]\nGJ = 0.9\n", "u.toml"),
      8);
  EXPECT_EQ(uniform.blade.property_factors.GJ, std::vector<double>(8, 0.9));
  try {
    input::with_elements(c, 8);
    ADD_FAILURE() << "a per-element factor was re-meshed";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("blade.property_factors.b_s"), std::string::npos) << e.what();
  }
}

TEST(PropertyFactors, BadFactorsAreOneLineNamingFileAndKey) {
  const std::string box = case_text("cases/boxbeam.toml") + "\n[blade.property_factors]\n";
  const std::string generic = case_text("cases/generic.toml") + "\n[blade.property_factors]\n";
  struct Bad {
    std::string text, expect;
  };
  const Bad bad[] = {
      {box + "EIy = 1.6\n", "blade.property_factors.EIy: must be in [0.5, 1.5] (got 1.6)"},
      {box + "GJ = [1.0, 1.0, 0.4, 1.0, 1.0]\n",
       "blade.property_factors.GJ[2]: must be in [0.5, 1.5] (got 0.4)"},
      {box + "mass = [1.0, 1.0]\n",
       "blade.property_factors.mass: expected 5 values (one per element), got 2"},
      {box + "EA = 1.0\n",
       "blade.property_factors.EA: unknown key (known keys: mass, EIy, EIz, GJ, b_s, h_s, t_b, t_h)"},
      {box + "t_h = \"1\"\n", "blade.property_factors.t_h: expected a number"},
      {generic + "b_s = 1.1\n", "blade.property_factors.b_s: only allowed with section = \"boxbeam\""},
      // t_b = 0.3 in, h_s = 1.2 in: a factor 1.5 on t_b with 0.75 on h_s closes the hollow.
      {box + "t_b = 1.5\nh_s = [1.0, 0.75, 1.0, 1.0, 1.0]\n",
       "blade.property_factors.t_b: the built box has no hollow at element 1"},
  };
  for (const Bad& b : bad) {
    const std::string what = input_error(b.text);
    EXPECT_EQ(what.find('\n'), std::string::npos) << what;
    EXPECT_EQ(what.rfind("f.toml:", 0), 0u) << what;
    EXPECT_NE(what.find(b.expect), std::string::npos) << what;
  }
}
