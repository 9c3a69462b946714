// The design space (src/rotoropt/section/design_space.*): the free variables a case selects, their
// names, bounds, scale factors and initial values, and the selection map between the free vector x
// and the design vector D, with its Jacobian checked against differences.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <string>
#include <vector>

#include "rotoropt/core/errors.hpp"
#include "rotoropt/input/case_input.hpp"
#include "rotoropt/input/remesh.hpp"
#include "rotoropt/section/design.hpp"
#include "rotoropt/section/design_space.hpp"
#include "test_support.hpp"

namespace {

using rotoropt::InputError;
using rotoropt::input::CaseInput;
using rotoropt::section::DesignSpace;

CaseInput shipped(const std::string& name) {
  return rotoropt::input::read_case(rotoropt::test::source_path("cases/" + name));
}

DesignSpace space_of(const CaseInput& c) {
  return DesignSpace(c, rotoropt::section::make_section_model(c));
}

// "name[e]" for e = 1..elements of each name, element-major.
std::vector<std::string> element_major(const std::vector<std::string>& names, std::vector<int> elements) {
  std::vector<std::string> out;
  for (int e : elements)
    for (const auto& n : names) out.push_back(n + "[" + std::to_string(e) + "]");
  return out;
}

TEST(DesignSpace, GenericDvCaseHasThePapersTwentyFiveVariables) {
  const CaseInput c = shipped("generic-dv.toml");
  const DesignSpace s = space_of(c);
  ASSERT_EQ(s.size(), 25);
  EXPECT_EQ(s.full_size(), 30);
  EXPECT_EQ(s.names(),
            element_major({"m_ns", "y_ns", "EIy_scale", "EIz_scale", "GJ_scale"}, {1, 2, 3, 4, 5}));
  EXPECT_EQ(s.names()[0], "m_ns[1]");
  EXPECT_EQ(s.names()[24], "GJ_scale[5]");
  // docs/model.md §8 bounds, §8 initial design (1 % m_ns at 0.05c, unit scales), §9 scale factors.
  const double lo[] = {0.0, -0.20, 0.5, 0.5, 0.5}, hi[] = {0.25, 0.20, 1.5, 1.5, 1.5};
  const double x0[] = {0.01, 0.05, 1.0, 1.0, 1.0}, scale[] = {1.0, 0.2, 0.01, 0.01, 0.01};
  for (int i = 0; i < 25; ++i) {
    EXPECT_EQ(s.lower()[i], lo[i % 5]) << s.names()[i];
    EXPECT_EQ(s.upper()[i], hi[i % 5]) << s.names()[i];
    EXPECT_EQ(s.x0()[i], x0[i % 5]) << s.names()[i];
    EXPECT_EQ(s.scale()[i], scale[i % 5]) << s.names()[i];
  }
  // The free entries are D's entries 0, 1, 3, 4, 5 of each element (y0, entry 2, is fixed).
  for (int i = 0; i < 25; ++i) {
    const int which[] = {0, 1, 3, 4, 5};
    EXPECT_EQ(s.variables()[i].index, 6 * (i / 5) + which[i % 5]);
    EXPECT_EQ(s.variables()[i].element, i / 5);
  }
  // The names agree with section::design_names at the same D index.
  const auto all = rotoropt::section::design_names(rotoropt::section::make_section_model(c));
  for (const auto& v : s.variables()) EXPECT_EQ(all[v.index], v.name);
}

TEST(DesignSpace, ShippedCasesFreeAllThirtyVariables) {
  const DesignSpace g = space_of(shipped("generic.toml"));
  ASSERT_EQ(g.size(), 30);
  EXPECT_EQ(g.names(),
            element_major({"m_ns", "y_ns", "y0", "EIy_scale", "EIz_scale", "GJ_scale"}, {1, 2, 3, 4, 5}));
  EXPECT_EQ(g.lower()[2], -0.10);
  EXPECT_EQ(g.upper()[2], 0.10);
  EXPECT_EQ(g.scale()[2], 0.1);
  EXPECT_TRUE(g.x0().isApprox(g.D0()));

  const DesignSpace b = space_of(shipped("boxbeam.toml"));
  ASSERT_EQ(b.size(), 30);
  EXPECT_EQ(b.names(), element_major({"m_ns", "y_ns", "b_s", "h_s", "t_b", "t_h"}, {1, 2, 3, 4, 5}));
  // cases/boxbeam.toml: b_s 3.0, h_s 1.2, t_b = t_h = 0.3 in; 1 % m_ns at 0.05c.
  const double x0[] = {0.01, 0.05, 3.0, 1.2, 0.3, 0.3};
  const double lo[] = {0.0, -0.20, 2.50, 1.00, 0.20, 0.20}, hi[] = {0.25, 0.20, 3.50, 1.27, 0.49, 0.50};
  for (int i = 0; i < 30; ++i) {
    EXPECT_EQ(b.x0()[i], x0[i % 6]) << b.names()[i];
    EXPECT_EQ(b.lower()[i], lo[i % 6]) << b.names()[i];
    EXPECT_EQ(b.upper()[i], hi[i % 6]) << b.names()[i];
  }
}

TEST(DesignSpace, SubsetIsElementMajorInTheOrderOfD) {
  CaseInput c = shipped("generic-dv.toml");
  c.design_variables.variables = {0, 5};  // m_ns, GJ_scale
  c.design_variables.elements = {2, 4};
  ASSERT_TRUE(c.design_variables.elements_given);
  const DesignSpace s = space_of(c);
  EXPECT_EQ(s.names(), (std::vector<std::string>{"m_ns[2]", "GJ_scale[2]", "m_ns[4]", "GJ_scale[4]"}));
  EXPECT_EQ(s.variables()[1].index, 6 * 1 + 5);
  EXPECT_EQ(s.variables()[2].index, 6 * 3 + 0);
}

TEST(DesignSpace, FullDesignReplacesOnlyTheFreeEntries) {
  const DesignSpace s = space_of(shipped("generic-dv.toml"));
  EXPECT_EQ(s.full_design(s.x0()), s.D0());
  Eigen::VectorXd x = s.x0();
  for (int i = 0; i < s.size(); ++i) x[i] += 0.001 * (i + 1);
  const Eigen::VectorXd D = s.full_design(x);
  for (int e = 0; e < 5; ++e) {
    EXPECT_EQ(D[6 * e + 2], s.D0()[6 * e + 2]);  // y0 is fixed
    EXPECT_DOUBLE_EQ(D[6 * e + 0], 0.01 + 0.001 * (5 * e + 1));
    EXPECT_DOUBLE_EQ(D[6 * e + 5], 1.0 + 0.001 * (5 * e + 5));
  }
  EXPECT_EQ(s.free_values(D), x);
}

// A smooth function of D with every entry acting, and its exact gradient.
double F(const Eigen::VectorXd& D) {
  double f = 0.0;
  for (Eigen::Index k = 0; k < D.size(); ++k)
    f += (k + 1) * D[k] * D[k] + std::sin(D[k] * D[(k + 1) % D.size()]);
  return f;
}
Eigen::VectorXd dF(const Eigen::VectorXd& D) {
  const Eigen::Index n = D.size();
  Eigen::VectorXd g(n);
  for (Eigen::Index k = 0; k < n; ++k) {
    const Eigen::Index next = (k + 1) % n, prev = (k + n - 1) % n;
    g[k] = 2.0 * (k + 1) * D[k] + std::cos(D[k] * D[next]) * D[next] + std::cos(D[prev] * D[k]) * D[prev];
  }
  return g;
}

TEST(DesignSpace, FreeGradientAndJacobianAgreeWithDifferences) {
  CaseInput c = shipped("boxbeam.toml");
  c.design_variables.given = true;  // a selection made in code: y_ns, b_s, t_b on elements 1, 3, 5
  c.design_variables.variables = {1, 2, 4};
  c.design_variables.elements = {1, 3, 5};
  c.design_variables.elements_given = true;
  const DesignSpace s = space_of(c);
  ASSERT_EQ(s.size(), 9);
  const Eigen::VectorXd x = s.x0();
  const Eigen::VectorXd g = s.free_gradient(dF(s.full_design(x)));
  const double h = 1e-6;
  for (int i = 0; i < s.size(); ++i) {
    Eigen::VectorXd xp = x, xm = x;
    xp[i] += h;
    xm[i] -= h;
    const double fd = (F(s.full_design(xp)) - F(s.full_design(xm))) / (2 * h);
    EXPECT_NEAR(g[i], fd, 1e-7 * std::max(1.0, std::abs(fd))) << s.names()[i];
    // dD/dx column i: the difference of full_design is exactly the unit vector at the free index.
    const Eigen::VectorXd col = (s.full_design(xp) - s.full_design(xm)) / (2 * h);
    EXPECT_TRUE(col.isApprox(s.jacobian().col(i), 1e-9)) << s.names()[i];
    EXPECT_EQ(s.jacobian().col(i).sum(), 1.0);
  }
  const Eigen::VectorXd any = Eigen::VectorXd::LinSpaced(s.full_size(), -1.0, 2.0);
  EXPECT_TRUE((s.jacobian().transpose() * any).isApprox(s.free_gradient(any)));
}

TEST(DesignSpace, WrongSizesAreClearErrors) {
  const DesignSpace s = space_of(shipped("generic-dv.toml"));
  const auto message = [](auto&& f) -> std::string {
    try {
      f();
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    return "no std::invalid_argument";
  };
  const std::string a = message([&] { s.full_design(Eigen::VectorXd::Zero(30)); });
  EXPECT_NE(a.find("has 30 entries, expected 25"), std::string::npos) << a;
  const std::string b = message([&] { s.free_gradient(Eigen::VectorXd::Zero(25)); });
  EXPECT_NE(b.find("has 25 entries, expected 30"), std::string::npos) << b;
  const std::string d = message([&] { s.free_values(Eigen::VectorXd::Zero(0)); });
  EXPECT_NE(d.find("has 0 entries, expected 30"), std::string::npos) << d;
  // A section model of another case.
  const CaseInput c = shipped("generic-dv.toml");
  const CaseInput other = rotoropt::input::with_elements(shipped("generic.toml"), 4);
  EXPECT_THROW(DesignSpace(c, rotoropt::section::make_section_model(other)), std::invalid_argument);
}

TEST(DesignSpace, RefusesASelectionThatDoesNotFitTheCase) {
  // Without a table the default bounds are not checked on reading (analyze does not need them),
  // but a design space cannot start outside them: EIy_scale = 1.6 > 1.5.
  std::ifstream in(rotoropt::test::source_path("cases/generic.toml"));
  std::string text{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  const auto at = text.find("EIy_scale = 1.0");
  ASSERT_NE(at, std::string::npos);
  text.replace(at, 15, "EIy_scale = 1.6");
  const CaseInput c = rotoropt::input::parse_case(text, "g.toml");
  try {
    space_of(c);
    ADD_FAILURE() << "no InputError";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_EQ(m.rfind("g.toml: design.EIy_scale: initial value 1.6", 0), 0u) << m;
  }
  // A selection of elements made for another mesh (the case's elements changed behind the parser).
  CaseInput remeshed = shipped("generic-dv.toml");
  remeshed.blade.elements = 4;
  remeshed.blade.element_edges = {0.0, 0.25, 0.5, 0.75, 1.0};
  for (auto* v : {&remeshed.design.m_ns, &remeshed.design.y_ns, &remeshed.design.y0,
                  &remeshed.design.EIy_scale, &remeshed.design.EIz_scale, &remeshed.design.GJ_scale})
    v->resize(4);
  EXPECT_THROW(space_of(remeshed), InputError);
}

TEST(DesignSpace, ACaseBuiltInCodeFreesEverything) {
  // No [design_variables]: all six on every element, default bounds (a CaseInput from test_support).
  const DesignSpace s = space_of(rotoropt::test::boxbeam_case(3));
  EXPECT_EQ(s.size(), 18);
  EXPECT_EQ(s.upper()[4], 0.49);  // t_b[1]
  EXPECT_EQ(s.lower()[2], 2.50);  // b_s[1]
}

TEST(DesignSpace, RemeshedCaseWithoutElementsFreesEveryNewElement) {
  const DesignSpace s = space_of(rotoropt::input::with_elements(shipped("generic.toml"), 8));
  EXPECT_EQ(s.size(), 48);
  EXPECT_EQ(s.names().back(), "GJ_scale[8]");
}

}  // namespace
