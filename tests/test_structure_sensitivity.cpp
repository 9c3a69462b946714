// Structure-stage design sensitivities (Eq. 6, Eq. 7 and the mode shapes) against central finite
// differences of the structure analysis itself, for every design variable of both blades.
#include <gtest/gtest.h>
#include <algorithm>

#include <cmath>
#include <map>

#include "gradient_checker.hpp"
#include "rotoropt/input/case_input.hpp"
#include "rotoropt/response/modal_residual.hpp"
#include "rotoropt/section/design.hpp"
#include "rotoropt/sensitivity/structure_sensitivity.hpp"
#include "rotoropt/structure/blade_structure.hpp"
#include "rotoropt/structure/modes.hpp"
#include "test_support.hpp"

using namespace rotoropt;

namespace {

struct StructureAt {
  structure::StructureResult st;
  double ratio = 0.0;
};

StructureAt analyze(const structure::BladeMesh& mesh, const section::SectionModel& model,
                    const Eigen::VectorXd& D, double Ib) {
  const auto sec = section::element_sections<double>(model, D);
  StructureAt a{structure::analyze_structure(mesh, sec), 0.0};
  a.ratio = a.st.autorotation_inertia / Ib;
  return a;
}

void check_case(const char* file) {
  SCOPED_TRACE(file);
  const auto c = input::read_case(test::source_path(std::string("cases/") + file));
  const auto mesh = structure::make_blade_mesh(c);
  const auto model = section::make_section_model(c);
  const Eigen::VectorXd D = section::initial_design(c);
  const double Ib = structure::autorotation_inertia<double>(
      mesh, section::element_sections<double>(model, section::baseline_design(c)));
  const StructureAt base = analyze(mesh, model, D, Ib);
  // The response modes (12: 3L 3F 3T 3A) and the first ten frequencies.
  const auto shapes = response::select_modes(base.st.modes, 12,
                                             {structure::Motion::lag, structure::Motion::flap,
                                              structure::Motion::torsion, structure::Motion::axial});
  const auto s = sensitivity::structure_sensitivity(mesh, model, D, base.st, Ib, shapes);
  const auto names = section::design_names(model);
  const Eigen::MatrixXd& M = base.st.matrices.M;
  ASSERT_EQ(s.domega2.cols(), D.size());
  for (int j = 0; j < D.size(); ++j) {
    // The eigen-solution carries an absolute noise of about 1e-10 in ω² (λ_max ε cond: the axial
    // modes sit near 150/rev), so the step is 1e-3 of the variable's scale, with the fourth-order
    // central stencil (f(−2h) − 8 f(−h) + 8 f(h) − f(2h)) / 12h to keep truncation below the noise.
    const double h = 1e-3 * std::max(std::abs(D[j]), 1.0);
    std::vector<StructureAt> at;
    for (double k : {-2.0, -1.0, 1.0, 2.0}) {
      Eigen::VectorXd Dk = D;
      Dk[j] += k * h;
      at.push_back(analyze(mesh, model, Dk, Ib));
    }
    auto stencil = [&](auto f) {
      return ((f(at[0]) - 8.0 * f(at[1]) + 8.0 * f(at[2]) - f(at[3])) / (12 * h)).eval();
    };
    for (int i = 0; i < 10; ++i) {
      const double fd =
          stencil([&](const StructureAt& a) { return Eigen::Matrix<double, 1, 1>(a.st.modes.omega2[i]); })[0];
      const double fdw = stencil([&](const StructureAt& a) {
        return Eigen::Matrix<double, 1, 1>(std::sqrt(a.st.modes.omega2[i]));
      })[0];
      // relative 1e-5, plus the eigenvalue noise (≈ 1e-10 / h, times the stencil weights)
      const double tol = 1e-5 * std::abs(fd) + 5e-7 * std::max(1.0, base.st.modes.omega2[i]);
      EXPECT_NEAR(s.domega2(i, j), fd, tol) << names[j] << " mode " << base.st.modes.info[i].label;
      EXPECT_NEAR(s.dfrequency(i, j), fdw, tol / std::sqrt(base.st.modes.omega2[i])) << names[j];
    }
    for (std::size_t c2 = 0; c2 < shapes.size(); ++c2) {
      const int i = shapes[c2];
      const Eigen::VectorXd phi = base.st.modes.shapes.col(i);
      // The eigen-solver's sign is arbitrary: align each perturbed shape with the base one.
      const Eigen::VectorXd fd = stencil([&](const StructureAt& a) {
        Eigen::VectorXd v = a.st.modes.shapes.col(i);
        return (v.dot(M * phi) < 0 ? -v : v).eval();
      });
      const double scale = std::max(fd.cwiseAbs().maxCoeff(), phi.cwiseAbs().maxCoeff());
      EXPECT_LT((s.dshapes[j].col(c2) - fd).cwiseAbs().maxCoeff(), 1e-5 * scale)
          << names[j] << " shape " << base.st.modes.info[i].label;
    }
    const double fd_ratio =
        stencil([](const StructureAt& a) { return Eigen::Matrix<double, 1, 1>(a.ratio); })[0];
    EXPECT_NEAR(s.dautorotation_ratio[j], fd_ratio, 1e-8 * std::max(1.0, std::abs(fd_ratio))) << names[j];
  }

  // The same through the step-choosing checker, every variable at once, with the tolerances above:
  // ω² and ω of the first ten modes (1e-5), the response mode shapes (1e-5), I/I_b (1e-8). The
  // analyses are shared between the three checks, which visit the same points.
  std::map<std::vector<double>, StructureAt> cache;
  const auto at = [&](const Eigen::VectorXd& y) -> const StructureAt& {
    const std::vector<double> key(y.data(), y.data() + y.size());
    auto it = cache.find(key);
    if (it == cache.end()) it = cache.emplace(key, analyze(mesh, model, y, Ib)).first;
    return it->second;
  };
  sensitivity::GradientCheckOptions options;
  options.variable_names = names;
  const Eigen::VectorXd scale = test::unit_or_magnitude(D);
  const auto frequencies = [&](const Eigen::VectorXd& y) {
    const Eigen::VectorXd w2 = at(y).st.modes.omega2.head(10);
    Eigen::VectorXd v(20);
    v << w2, w2.cwiseSqrt();
    return v;
  };
  Eigen::MatrixXd dfreq(20, D.size());
  dfreq << s.domega2.topRows(10), s.dfrequency.topRows(10);
  options.tolerance = 1e-5;
  EXPECT_GRADIENT_MATCHES_WITH(frequencies, D, scale, dfreq, options);
  const Eigen::Index n = M.rows();
  const auto mode_shapes = [&](const Eigen::VectorXd& y) {
    Eigen::VectorXd v(n * static_cast<Eigen::Index>(shapes.size()));
    for (std::size_t c2 = 0; c2 < shapes.size(); ++c2) {
      const Eigen::VectorXd phi = base.st.modes.shapes.col(shapes[c2]);
      const Eigen::VectorXd w = at(y).st.modes.shapes.col(shapes[c2]);
      v.segment(static_cast<Eigen::Index>(c2) * n, n) = w.dot(M * phi) < 0 ? -w : w;
    }
    return v;
  };
  Eigen::MatrixXd dshape(n * static_cast<Eigen::Index>(shapes.size()), D.size());
  for (int j = 0; j < D.size(); ++j) dshape.col(j) = s.dshapes[j].reshaped();
  // Each shape's entries against the larger of |φ| and |∂φ/∂D| over the shape, as above.
  options.absolute_floor.resize(dshape.rows());
  for (std::size_t c2 = 0; c2 < shapes.size(); ++c2) {
    const auto rows = Eigen::seqN(static_cast<Eigen::Index>(c2) * n, n);
    options.absolute_floor(rows).setConstant(
        std::max(dshape(rows, Eigen::all).cwiseAbs().maxCoeff(),
                 base.st.modes.shapes.col(shapes[c2]).cwiseAbs().maxCoeff()));
  }
  EXPECT_GRADIENT_MATCHES_WITH(mode_shapes, D, scale, dshape, options);
  options.absolute_floor.resize(0);
  const auto ratio = [&](const Eigen::VectorXd& y) { return Eigen::VectorXd::Constant(1, at(y).ratio); };
  options.tolerance = 1e-8;
  EXPECT_GRADIENT_MATCHES_WITH(ratio, D, scale, Eigen::MatrixXd(s.dautorotation_ratio), options);
}

}  // namespace

TEST(StructureSensitivity, GenericBladeMatchesCentralDifferences) {
  check_case("generic.toml");
}

TEST(StructureSensitivity, BoxBeamBladeMatchesCentralDifferences) {
  check_case("boxbeam.toml");
}

// A subset of variables gives the same columns as all of them and leaves the others empty; asking the
// blade-model sensitivity for a variable that was not computed is an error.
TEST(StructureSensitivity, SubsetOfVariables) {
  const auto c = input::read_case(test::source_path("cases/boxbeam.toml"));
  const auto mesh = structure::make_blade_mesh(c);
  const auto model = section::make_section_model(c);
  const Eigen::VectorXd D = section::initial_design(c);
  const auto st = structure::analyze_structure(mesh, section::element_sections<double>(model, D));
  const std::vector<int> shapes = {0, 1, 2};
  const auto all = sensitivity::structure_sensitivity(mesh, model, D, st, 1.0, shapes);
  const std::vector<int> subset = {4, 17, 29};
  const auto sub = sensitivity::structure_sensitivity(mesh, model, D, st, 1.0, shapes, subset);
  for (int j = 0; j < D.size(); ++j) {
    const bool in = std::find(subset.begin(), subset.end(), j) != subset.end();
    if (!in) {
      EXPECT_EQ(sub.dshapes[j].size(), 0) << j;
      EXPECT_EQ(sub.dfrequency.col(j).cwiseAbs().maxCoeff(), 0.0) << j;
      continue;
    }
    EXPECT_LT((sub.dshapes[j] - all.dshapes[j]).cwiseAbs().maxCoeff(),
              1e-13 * all.dshapes[j].cwiseAbs().maxCoeff());
    EXPECT_LT((sub.dfrequency.col(j) - all.dfrequency.col(j)).cwiseAbs().maxCoeff(), 1e-13);
    EXPECT_EQ(sub.dautorotation_ratio[j], all.dautorotation_ratio[j]);
  }
  EXPECT_THROW(sensitivity::structure_sensitivity(mesh, model, D, st, 1.0, shapes, {30}),
               std::invalid_argument);
}
