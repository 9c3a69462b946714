// optimum.toml as an edit of the user's case file (input/case_writer.hpp): only the lines holding
// design values change, the file reads back as the same case with design D, and its analysis is the
// analysis at D.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <iterator>
#include <regex>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "rotoropt/core/errors.hpp"
#include "rotoropt/input/case_input.hpp"
#include "rotoropt/input/case_writer.hpp"
#include "rotoropt/pipeline/analysis.hpp"
#include "rotoropt/section/design.hpp"
#include "test_support.hpp"

namespace rotoropt {
namespace {

using input::CaseInput;
constexpr int kPer = input::kDesignPerElement;

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

std::vector<std::string> split_lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) out.push_back(line);
  return out;
}

// A line diff (longest common subsequence): the lines of `a` not kept, and the lines of `b` added.
struct LineDiff {
  std::vector<std::string> removed, added;
};
LineDiff diff_lines(const std::vector<std::string>& a, const std::vector<std::string>& b) {
  const std::size_t n = a.size(), m = b.size();
  std::vector<std::vector<int>> L(n + 1, std::vector<int>(m + 1, 0));
  for (std::size_t i = n; i-- > 0;)
    for (std::size_t j = m; j-- > 0;)
      L[i][j] = a[i] == b[j] ? L[i + 1][j + 1] + 1 : std::max(L[i + 1][j], L[i][j + 1]);
  LineDiff d;
  std::size_t i = 0, j = 0;
  while (i < n || j < m) {
    if (i < n && j < m && a[i] == b[j]) {
      ++i, ++j;
    } else if (j < m && (i == n || L[i][j + 1] >= L[i + 1][j])) {
      d.added.push_back(b[j++]);
    } else {
      d.removed.push_back(a[i++]);
    }
  }
  return d;
}

// The comment of a line ("# ..." to its end), empty if none (case files have no '#' in strings).
std::string comment_of(const std::string& line) {
  const auto k = line.find('#');
  return k == std::string::npos ? std::string() : line.substr(k);
}

// A line that sets one of the design keys (or the baseline spar the writer keeps with new dimensions).
bool is_design_line(const std::string& line) {
  static const std::regex key(
      R"(^\s*(m_ns|y_ns|y0|EIy_scale|EIz_scale|GJ_scale|b_s|h_s|t_b|t_h|baseline_(b_s|h_s|t_b|t_h))\s*=)");
  return std::regex_search(line, key);
}

const char* kHeader = "The optimum of a test case.\nSecond line.";

// The edited text, checking the line-by-line property: the header first, then the input with only
// design lines replaced or added (`extra_design_lines`: other lines of multi-line design arrays), each
// replaced line's comment kept.
std::string edit_and_diff(const std::string& text, const CaseInput& c, const Eigen::VectorXd& D,
                          const std::vector<std::string>& extra_design_lines = {}) {
  const std::string out = input::case_with_design(text, "<test>", c, D, kHeader);
  EXPECT_EQ(out.rfind("# The optimum of a test case.\n# Second line.\n", 0), 0u) << out;
  const std::vector<std::string> in_lines = split_lines(text);
  std::vector<std::string> out_lines = split_lines(out);
  out_lines.erase(out_lines.begin(), out_lines.begin() + 2);
  const LineDiff d = diff_lines(in_lines, out_lines);
  auto design_line = [&](const std::string& l) {
    return is_design_line(l) ||
           std::find(extra_design_lines.begin(), extra_design_lines.end(), l) != extra_design_lines.end();
  };
  for (const auto& l : d.removed) EXPECT_TRUE(design_line(l)) << "removed: " << l;
  for (const auto& l : d.added) EXPECT_TRUE(design_line(l) || is_design_line(l)) << "added: " << l;
  // Every comment of the input is still there, as often.
  for (const auto& l : in_lines) {
    const std::string cm = comment_of(l);
    if (cm.empty()) continue;
    auto count = [&](const std::vector<std::string>& ls) {
      return std::count_if(ls.begin(), ls.end(), [&](const std::string& x) { return comment_of(x) == cm; });
    };
    EXPECT_EQ(count(out_lines), count(in_lines)) << cm;
  }
  return out;
}

void expect_same_distribution(const input::Distribution& a, const input::Distribution& b, const char* what) {
  EXPECT_EQ(a.values, b.values) << what;
}

// Everything the case says but the design.
void expect_same_case_except_design(const CaseInput& a, const CaseInput& b) {
  EXPECT_EQ(a.rotor.blades, b.rotor.blades);
  EXPECT_EQ(a.rotor.hub_offset, b.rotor.hub_offset);
  EXPECT_EQ(a.rotor.precone_deg, b.rotor.precone_deg);
  EXPECT_EQ(a.rotor.root, b.rotor.root);
  EXPECT_EQ(a.rotor.flap_spring, b.rotor.flap_spring);
  EXPECT_EQ(a.rotor.lag_spring, b.rotor.lag_spring);
  EXPECT_EQ(a.rotor.lag_damper, b.rotor.lag_damper);
  EXPECT_EQ(a.blade.elements, b.blade.elements);
  EXPECT_EQ(a.blade.element_edges, b.blade.element_edges);
  EXPECT_EQ(a.blade.section, b.blade.section);
  const auto &p = a.blade.properties, &q = b.blade.properties;
  EXPECT_EQ(p.station, q.station);
  expect_same_distribution(p.mass, q.mass, "mass");
  expect_same_distribution(p.EIy, q.EIy, "EIy");
  expect_same_distribution(p.EIz, q.EIz, "EIz");
  expect_same_distribution(p.GJ, q.GJ, "GJ");
  expect_same_distribution(p.EA, q.EA, "EA");
  expect_same_distribution(p.km1, q.km1, "km1");
  expect_same_distribution(p.km2, q.km2, "km2");
  expect_same_distribution(p.kA, q.kA, "kA");
  expect_same_distribution(p.eg, q.eg, "eg");
  expect_same_distribution(p.eA, q.eA, "eA");
  expect_same_distribution(p.twist_deg, q.twist_deg, "twist_deg");
  ASSERT_EQ(a.blade.boxbeam.has_value(), b.blade.boxbeam.has_value());
  if (a.blade.boxbeam) {
    const auto &x = *a.blade.boxbeam, &y = *b.blade.boxbeam;
    EXPECT_EQ(x.youngs_modulus_psi, y.youngs_modulus_psi);
    EXPECT_EQ(x.shear_modulus_psi, y.shear_modulus_psi);
    EXPECT_EQ(x.weight_density_lb_in3, y.weight_density_lb_in3);
    EXPECT_EQ(x.rotor_speed_rpm, y.rotor_speed_rpm);
    EXPECT_EQ(x.radius_in, y.radius_in);
    // The baseline spar (m0, I_b) is the input's: given, or its dimensions.
    EXPECT_EQ(y.baseline_b_s, x.baseline_b_s.empty() ? x.b_s : x.baseline_b_s);
    EXPECT_EQ(y.baseline_h_s, x.baseline_h_s.empty() ? x.h_s : x.baseline_h_s);
    EXPECT_EQ(y.baseline_t_b, x.baseline_t_b.empty() ? x.t_b : x.baseline_t_b);
    EXPECT_EQ(y.baseline_t_h, x.baseline_t_h.empty() ? x.t_h : x.baseline_t_h);
  }
  const auto &u = a.design_variables, &v = b.design_variables;
  EXPECT_EQ(u.given, v.given);
  EXPECT_EQ(u.elements_given, v.elements_given);
  EXPECT_EQ(u.variables, v.variables);
  EXPECT_EQ(u.elements, v.elements);
  EXPECT_EQ(u.lower, v.lower);
  EXPECT_EQ(u.upper, v.upper);
  ASSERT_TRUE(a.aero && b.aero && a.flight && b.flight && a.trim && b.trim);
  EXPECT_EQ(a.aero->lock_number, b.aero->lock_number);
  EXPECT_EQ(a.aero->solidity, b.aero->solidity);
  EXPECT_EQ(a.aero->chord, b.aero->chord);
  EXPECT_EQ(a.aero->cl_alpha, b.aero->cl_alpha);
  EXPECT_EQ(a.aero->cd0, b.aero->cd0);
  EXPECT_EQ(a.aero->cm0, b.aero->cm0);
  EXPECT_EQ(a.aero->inflow, b.aero->inflow);
  EXPECT_EQ(a.aero->reverse_flow, b.aero->reverse_flow);
  EXPECT_EQ(a.flight->advance_ratio, b.flight->advance_ratio);
  EXPECT_EQ(a.trim->type, b.trim->type);
  EXPECT_EQ(a.trim->CW_over_sigma, b.trim->CW_over_sigma);
  EXPECT_EQ(a.trim->CT_over_sigma, b.trim->CT_over_sigma);
  EXPECT_EQ(a.trim->fuselage_drag, b.trim->fuselage_drag);
  EXPECT_EQ(a.trim->cg_below_hub, b.trim->cg_below_hub);
  EXPECT_EQ(a.trim->theta0_deg, b.trim->theta0_deg);
  EXPECT_EQ(a.trim->theta1c_deg, b.trim->theta1c_deg);
  EXPECT_EQ(a.trim->theta1s_deg, b.trim->theta1s_deg);
  EXPECT_EQ(a.trim->shaft_tilt_deg, b.trim->shaft_tilt_deg);
  EXPECT_EQ(a.trim->inflow_ratio, b.trim->inflow_ratio);
  EXPECT_EQ(a.analysis.modes, b.analysis.modes);
  EXPECT_EQ(a.analysis.time_elements, b.analysis.time_elements);
  EXPECT_EQ(a.analysis.time_order, b.analysis.time_order);
  EXPECT_EQ(a.analysis.stability_modes, b.analysis.stability_modes);
  EXPECT_EQ(a.analysis.floquet_steps, b.analysis.floquet_steps);
  EXPECT_EQ(a.analysis.floquet_samples, b.analysis.floquet_samples);
  EXPECT_EQ(a.analysis.structural_damping, b.analysis.structural_damping);
  EXPECT_EQ(a.analysis.tolerance, b.analysis.tolerance);
  EXPECT_EQ(a.analysis.max_iterations, b.analysis.max_iterations);
  EXPECT_EQ(a.analysis.max_run_seconds, b.analysis.max_run_seconds);
  EXPECT_EQ(a.analysis.plausibility, b.analysis.plausibility);
  const auto &o = a.optimization, &w = b.optimization;
  EXPECT_EQ(o.given, w.given);
  EXPECT_EQ(o.optimizer, w.optimizer);
  EXPECT_EQ(o.sensitivity, w.sensitivity);
  EXPECT_EQ(o.max_iterations, w.max_iterations);
  EXPECT_EQ(o.ftol_rel, w.ftol_rel);
  EXPECT_EQ(o.ftol_abs, w.ftol_abs);
  ASSERT_EQ(o.stability.size(), w.stability.size());
  for (std::size_t i = 0; i < o.stability.size(); ++i) {
    EXPECT_EQ(o.stability[i].label, w.stability[i].label);
    EXPECT_EQ(o.stability[i].margin, w.stability[i].margin);
  }
  ASSERT_EQ(o.frequencies.size(), w.frequencies.size());
  for (std::size_t i = 0; i < o.frequencies.size(); ++i) {
    EXPECT_EQ(o.frequencies[i].label, w.frequencies[i].label);
    EXPECT_EQ(o.frequencies[i].lower, w.frequencies[i].lower);
    EXPECT_EQ(o.frequencies[i].upper, w.frequencies[i].upper);
  }
  EXPECT_EQ(o.autorotation_minimum, w.autorotation_minimum);
}

// The analysis of the written case equals the analysis of the input case at design D.
void expect_same_analysis(const CaseInput& written, const CaseInput& c, const Eigen::VectorXd& D) {
  pipeline::Options opt;
  opt.stability = false;
  const pipeline::Analysis a = pipeline::run(written, opt);
  const pipeline::Analysis b = pipeline::run(c, D, opt);
  ASSERT_EQ(a.design.size(), D.size());
  for (Eigen::Index i = 0; i < D.size(); ++i) EXPECT_EQ(a.design[i], D[i]) << i;
  const auto& wa = a.structure.modes.omega2;
  const auto& wb = b.structure.modes.omega2;
  ASSERT_EQ(wa.size(), wb.size());
  for (Eigen::Index k = 0; k < std::min<Eigen::Index>(wa.size(), 6); ++k)
    EXPECT_NEAR(wa[k], wb[k], 1e-12 * std::abs(wb[k])) << k;
  EXPECT_NEAR(a.autorotation_ratio, b.autorotation_ratio, 1e-12 * b.autorotation_ratio);
  ASSERT_TRUE(a.hub && b.hub);
  EXPECT_NEAR(a.hub->objective, b.hub->objective, 1e-12 * b.hub->objective);
  for (int k = 0; k < 6; ++k)
    EXPECT_NEAR(a.hub->amplitude_Nb[k], b.hub->amplitude_Nb[k], 1e-12 * b.hub->objective) << k;
}

// A design that changes every value: for each variable, points inside its bounds that differ
// between elements (golden-ratio fractions, long decimals).
Eigen::VectorXd changed_design(const CaseInput& c) {
  const auto& lo = input::default_lower_bounds(c.blade.section);
  const auto& hi = input::default_upper_bounds(c.blade.section);
  const Eigen::VectorXd D0 = section::initial_design(c);
  Eigen::VectorXd D = D0;
  for (Eigen::Index i = 0; i < D.size(); ++i) {
    const int j = static_cast<int>(i % kPer);
    const double f = 0.3 + 0.4 * std::fmod(0.6180339887498949 * static_cast<double>(i + 1), 1.0);
    D[i] = lo[j] + f * (hi[j] - lo[j]);
    EXPECT_NE(D[i], D0[i]) << i;
  }
  return D;
}

// The design read back from the written case.
Eigen::VectorXd design_of(const std::string& text) {
  return section::initial_design(input::parse_case(text, "<written>"));
}

void check_case_file(const std::string& rel) {
  const std::string path = test::source_path(rel);
  const std::string text = read_text(path);
  const CaseInput c = input::read_case(path);
  const Eigen::VectorXd D = changed_design(c);
  const std::string out = edit_and_diff(text, c, D);
  const CaseInput w = input::parse_case(out, "<written>");
  const Eigen::VectorXd Dw = section::initial_design(w);
  for (Eigen::Index i = 0; i < D.size(); ++i) EXPECT_EQ(Dw[i], D[i]) << i;
  expect_same_case_except_design(c, w);
  expect_same_analysis(w, c, D);
}

TEST(CaseWriter, BoxBeamCase3ChangesOnlyTheDesignLines) {
  check_case_file("cases/boxbeam-case3.toml");
}

TEST(CaseWriter, GenericOptChangesOnlyTheDesignLines) {
  check_case_file("cases/generic-opt.toml");
}

// Values within round-off of a bound (1e-13 here, as the optimizers leave them) are written as the
// bound; the others exactly.
TEST(CaseWriter, ValuesAtBoundsWithinRoundOffAreTheBound) {
  const std::string path = test::source_path("cases/boxbeam-case3.toml");
  const std::string text = read_text(path);
  const CaseInput c = input::read_case(path);
  const auto& lo = input::default_lower_bounds(c.blade.section);
  const auto& hi = input::default_upper_bounds(c.blade.section);
  Eigen::VectorXd D = changed_design(c), expected = D;
  D[0] = 2.8e-13, expected[0] = 0.0;                                // m_ns[1] above its lower bound 0
  D[kPer + 0] = -1e-13, expected[kPer + 0] = 0.0;                   // m_ns[2] below it
  D[1] = hi[1] - 1e-13, expected[1] = hi[1];                        // y_ns[1]
  D[2 * kPer + 2] = lo[2] + 1e-13, expected[2 * kPer + 2] = lo[2];  // b_s[3]
  D[4 * kPer + 5] = hi[5] + 1e-13, expected[4 * kPer + 5] = hi[5];  // t_h[5]
  D[3 * kPer + 4] = lo[4] + 1e-6;  // t_b[4]: a real distance from the bound stays
  expected[3 * kPer + 4] = D[3 * kPer + 4];
  const std::string out = edit_and_diff(text, c, D);
  const Eigen::VectorXd Dw = design_of(out);
  for (Eigen::Index i = 0; i < D.size(); ++i) EXPECT_EQ(Dw[i], expected[i]) << i;
  EXPECT_EQ(out.find("e-13"), std::string::npos) << out;
  EXPECT_NE(out.find("m_ns = [0.0, "), std::string::npos) << out;
  expect_same_case_except_design(c, input::parse_case(out, "<written>"));
  expect_same_analysis(input::parse_case(out, "<written>"), c, expected);
}

// Uniform values stay one number, printed shortest: 0.35 is "0.35", an integer value a TOML float
// ("1.0", not the integer "1"); an unchanged key keeps its text and its comment stays.
TEST(CaseWriter, UniformValuesArePrintedShortest) {
  const std::string path = test::source_path("cases/boxbeam-case3.toml");
  const std::string text = read_text(path);
  const CaseInput c = input::read_case(path);
  Eigen::VectorXd D = section::initial_design(c);
  for (int e = 0; e < c.blade.elements; ++e) {
    D[kPer * e + 0] = 0.2;        // m_ns
    D[kPer * e + 3] = 1.0;        // h_s, at its lower bound
    D[kPer * e + 4] = 0.35;       // t_b
    D[kPer * e + 5] = 1.0 / 3.0;  // t_h
  }
  const std::string out = edit_and_diff(text, c, D);
  for (const char* line : {"\nm_ns = 0.2\n", "\ny_ns = 0.05\n", "\nb_s = 3.0              # in\n",
                           "\nh_s = 1.0              # in\n", "\nt_b = 0.35              # in\n",
                           "\nt_h = 0.3333333333333333              # in\n",
                           "\nradius = 193.0         # in\nbaseline_b_s = 3.0\nbaseline_h_s = 1.2\n"
                           "baseline_t_b = 0.3\nbaseline_t_h = 0.3\n\n[design]\n"})
    EXPECT_NE(out.find(line), std::string::npos) << line << "\n" << out;
  const Eigen::VectorXd Dw = design_of(out);
  for (Eigen::Index i = 0; i < D.size(); ++i) EXPECT_EQ(Dw[i], D[i]) << i;
  // The unchanged design gives the input back (no baseline_ keys: the spar is the same).
  const std::string same = input::case_with_design(text, "<test>", c, section::initial_design(c), "");
  EXPECT_EQ(same, text);
}

// A [design] table with a multi-line array, comments inside and after it, and keys left to their
// defaults: entries are replaced in place, the defaulted keys that change are added at the end of the
// table.
TEST(CaseWriter, MultiLineArraysAndCommentsInTheDesignTable) {
  const std::string base = read_text(test::source_path("cases/generic-opt.toml"));
  const std::string old_design =
      "[design]\nm_ns = 0.01\ny_ns = 0.05\ny0 = 0.0\nEIy_scale = 1.0\nEIz_scale = 1.0\nGJ_scale = 1.0\n";
  const std::string new_design =
      "[design]\n"
      "# the initial design\n"
      "m_ns = [0.01, 0.02,   # root\n"
      "        0.03,\n"
      "        # middle\n"
      "        0.04, 0.05]   # tip\n"
      "y_ns = 0.05  # ahead of the axis\n"
      "EIy_scale = [ 1.0, 1.0, 1.0, 1.0, 1.0 ]\n"
      "\n"
      "# y0, EIz_scale and GJ_scale default\n";
  const auto at = base.find(old_design);
  ASSERT_NE(at, std::string::npos);
  const std::string text = base.substr(0, at) + new_design + base.substr(at + old_design.size());
  const CaseInput c = input::parse_case(text, "<multi-line>");
  Eigen::VectorXd D = section::initial_design(c);
  const double m_ns[5] = {0.015, 0.02, 0.035, 0.045, 0.055};
  const double y_ns[5] = {0.05, 0.06, 0.07, 0.08, 0.09};
  for (int e = 0; e < 5; ++e) {
    D[kPer * e + 0] = m_ns[e];
    D[kPer * e + 1] = y_ns[e];
    D[kPer * e + 3] = e == 2 ? 1.25 : 1.0;
    D[kPer * e + 5] = 0.75;  // GJ_scale: added
  }
  const std::string expected_design =
      "[design]\n"
      "# the initial design\n"
      "m_ns = [0.015, 0.02,   # root\n"
      "        0.035,\n"
      "        # middle\n"
      "        0.045, 0.055]   # tip\n"
      "y_ns = [0.05, 0.06, 0.07, 0.08, 0.09]  # ahead of the axis\n"
      "EIy_scale = [ 1.0, 1.0, 1.25, 1.0, 1.0 ]\n"
      "GJ_scale = 0.75\n"
      "\n"
      "# y0, EIz_scale and GJ_scale default\n";
  const std::string out = edit_and_diff(
      text, c, D,
      {"        0.03,", "        0.035,", "        0.04, 0.05]   # tip", "        0.045, 0.055]   # tip"});
  const std::string expected = "# The optimum of a test case.\n# Second line.\n" + base.substr(0, at) +
                               expected_design + base.substr(at + old_design.size());
  EXPECT_EQ(out, expected);
  const CaseInput w = input::parse_case(out, "<written>");
  const Eigen::VectorXd Dw = section::initial_design(w);
  for (Eigen::Index i = 0; i < D.size(); ++i) EXPECT_EQ(Dw[i], D[i]) << i;
  expect_same_case_except_design(c, w);
  expect_same_analysis(w, c, D);
}

// A case without a [design] table gets one at the end; an inline table gets its keys inside.
TEST(CaseWriter, MissingAndInlineDesignTables) {
  const std::string base = read_text(test::source_path("cases/generic-opt.toml"));
  const std::string old_design =
      "[design]\nm_ns = 0.01\ny_ns = 0.05\ny0 = 0.0\nEIy_scale = 1.0\nEIz_scale = 1.0\nGJ_scale = 1.0\n";
  const auto at = base.find(old_design);
  ASSERT_NE(at, std::string::npos);
  for (const std::string& replacement : {std::string(), std::string("design = { m_ns = 0.01 }\n")}) {
    // An inline table is a value of the root table: it goes before the first [table].
    std::string text = base;
    text.erase(at, old_design.size());
    if (!replacement.empty()) text.insert(text.find("[rotor]"), replacement);
    const CaseInput c = input::parse_case(text, "<design table>");
    Eigen::VectorXd D = section::initial_design(c);
    for (int e = 0; e < 5; ++e) D[kPer * e + 1] = 0.01 * e;  // y_ns
    const std::string out = input::case_with_design(text, "<test>", c, D, "");
    const std::string added = replacement.empty()
                                  ? "\n[design]\ny_ns = [0.0, 0.01, 0.02, 0.03, 0.04]\n"
                                  : "design = { m_ns = 0.01, y_ns = [0.0, 0.01, 0.02, 0.03, 0.04] }";
    EXPECT_NE(out.find(added), std::string::npos) << out;
    const Eigen::VectorXd Dw = design_of(out);
    for (Eigen::Index i = 0; i < D.size(); ++i) EXPECT_EQ(Dw[i], D[i]) << i;
  }
}

TEST(CaseWriter, RefusesAWrongDesign) {
  const std::string path = test::source_path("cases/generic-opt.toml");
  const std::string text = read_text(path);
  const CaseInput c = input::read_case(path);
  EXPECT_THROW(input::case_with_design(text, "<test>", c, Eigen::VectorXd::Zero(7), ""),
               std::invalid_argument);
  Eigen::VectorXd D = section::initial_design(c);
  D[3] = std::nan("");
  EXPECT_THROW(input::case_with_design(text, "<test>", c, D, ""), std::invalid_argument);
  EXPECT_THROW(input::case_with_design("[design\n", "<test>", c, section::initial_design(c), ""), InputError);
}

}  // namespace
}  // namespace rotoropt
