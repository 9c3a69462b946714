// The direct analytical sensitivities (docs/sensitivity.md) against fourth-order central differences of
// the whole analysis, computed here with the function values read independently of the library's
// function table. The requirement: every gradient entry within 1e-5 × that function's largest entry.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "rotoropt/input/case_input.hpp"
#include "rotoropt/pipeline/analysis.hpp"
#include "rotoropt/section/design.hpp"
#include "rotoropt/section/design_space.hpp"
#include "rotoropt/sensitivity/adjoint.hpp"
#include "rotoropt/sensitivity/direct.hpp"
#include "rotoropt/sensitivity/functions.hpp"
#include "test_support.hpp"

using namespace rotoropt;

namespace {

constexpr double kDeg = 180.0 / std::numbers::pi;

// Under AddressSanitizer (the CI's second pass, which looks for memory errors, not for numbers) every
// tenth variable is differenced: the same code paths at a tenth of the cost. The Release pass checks all.
#if defined(ROTOROPT_SANITIZED)
constexpr bool kSanitized = true;
#else
constexpr bool kSanitized = false;
#endif

// The functions, read straight from the analysis (not through sensitivity::function_values).
std::vector<double> read_functions(const pipeline::Analysis& a, const std::vector<std::string>& names) {
  std::vector<double> out;
  static const std::vector<std::string> loads = {"Fx4", "Fy4", "Fz4", "Mx4", "My4", "Mz4"};
  for (const auto& n : names) {
    double v = std::nan("");
    if (n == "objective") v = a.hub->objective;
    for (int i = 0; i < 6; ++i)
      if (n == loads[i]) v = a.hub->amplitude_Nb[i];
    if (n == "theta0") v = kDeg * a.response->trim.theta0;
    if (n == "theta1c") v = kDeg * a.response->trim.theta1c;
    if (n == "theta1s") v = kDeg * a.response->trim.theta1s;
    if (n == "shaft_tilt") v = kDeg * a.response->trim.alpha_s;
    if (n == "autorotation") v = a.autorotation_ratio;
    for (int k = 0; k < a.blade->basis.modes; ++k)
      if (n == "omega_" + a.blade->basis.labels[k]) v = a.blade->basis.omega[k];
    const bool fixed_states = a.multiblade && !a.multiblade->fixed_labels.empty();
    if (a.stability && !fixed_states)
      for (const auto& r : a.stability->roots) {
        if (n == "alpha_" + r.label) v = r.real;
        if (n == "omega_stab_" + r.label) v = r.imag;
      }
    if (a.multiblade)  // "<label>_<type>[n]" (n for N_b ≥ 5), a fixed state by its label
      for (const auto& r : a.multiblade->roots) {
        std::string name = r.label;
        if (r.multiblade != "fixed")
          name += "_" + r.multiblade +
                  (r.harmonic > 0 && a.multiblade->blades >= 5 ? std::to_string(r.harmonic) : "");
        if (n == "alpha_" + name) v = r.real;
        if (n == "omega_stab_" + name) v = r.imag;
      }
    out.push_back(v);
  }
  return out;
}

// ω_i of a perturbed analysis refined by two steps of inverse iteration, its Rayleigh quotient formed
// from products with M only (σ + xᵀM x₀ / xᵀM x for (K − σM) x = M x₀): the dense eigen-solution's
// absolute error, about ε λ_max (1e-7 in ω² at 50 elements), and a product with K (error ε ‖K‖) would
// otherwise be the differences' noise.
double refined_frequency(const pipeline::Analysis& a, int mode) {
  const Eigen::MatrixXd K = 0.5 * (a.structure.matrices.K + a.structure.matrices.K.transpose());
  const Eigen::MatrixXd M = 0.5 * (a.structure.matrices.M + a.structure.matrices.M.transpose());
  Eigen::VectorXd x = a.structure.modes.shapes.col(mode);
  double lambda = a.structure.modes.omega2[mode];
  for (int it = 0; it < 2; ++it) {
    const double sigma = lambda * (1.0 - 1e-9);
    const Eigen::VectorXd Mx0 = M * x;
    const Eigen::VectorXd y = Eigen::PartialPivLU<Eigen::MatrixXd>(K - sigma * M).solve(Mx0);
    lambda = sigma + y.dot(Mx0) / y.dot(M * y);
    x = y / std::sqrt(y.dot(M * y));
  }
  return std::sqrt(lambda);
}

struct Check {
  std::string worst_function, worst_variable;
  double worst = 0.0;  // |direct − fd| / max_j |fd_j|
  // The adjoint method on the same differences, and against the direct method.
  double worst_adjoint = 0.0, adjoint_vs_direct = 0.0;
  std::string worst_adjoint_function, adjoint_vs_direct_function;
  std::string table;  // per function: worst error, variable, largest entry
};

// Direct gradient against a 4th-order central difference of the whole analysis for the given free
// variables (all of the design space if empty). Tight Newton tolerance so that the differences carry
// the discretization's function, not the iteration's error.
Check check_direct(input::CaseInput c, const Eigen::VectorXd& D, std::vector<std::string> functions,
                   const std::vector<int>& which, bool stability, double fine_step = 1e-4,
                   double structure_step = 2e-3) {
  c.analysis.tolerance = 1e-12;
  c.analysis.max_iterations = 80;
  const pipeline::Problem problem = pipeline::make_problem(c);
  const section::DesignSpace space(c, problem.section_model);
  pipeline::Options opt;
  opt.stability = stability;
  const pipeline::Analysis base = pipeline::run(problem, D, opt);
  // Empty: every function the analysis has (the names only come from the library's table; the
  // values of the differences are read here).
  if (functions.empty()) functions = sensitivity::function_names(base, stability);
  std::vector<int> vars;  // indices into the free variables
  if (which.empty())
    for (int i = 0; i < space.size(); i += kSanitized ? 10 : 1) vars.push_back(i);
  else
    vars = which;
  std::vector<int> full;
  for (int i : vars) full.push_back(space.variables()[i].index);
  std::vector<std::pair<std::string, double>> timing;
  const Eigen::MatrixXd g = sensitivity::direct_gradient(problem, base, full, functions, timing);
  const Eigen::MatrixXd ga = sensitivity::adjoint_gradient(problem, base, full, functions, timing);
  const int nf = static_cast<int>(functions.size()), nv = static_cast<int>(vars.size());
  // Each function's largest entry over all the variables (the errors are relative to it): from the
  // differences themselves, except on the sanitizer's subset, where the direct gradient of all of them
  // stands in for the entries not differenced.
  Eigen::VectorXd largest = Eigen::VectorXd::Zero(nf);
  if (which.empty() && kSanitized) {
    std::vector<int> every;
    for (const auto& v : space.variables()) every.push_back(v.index);
    largest = sensitivity::direct_gradient(problem, base, every, functions, timing)
                  .rowwise()
                  .lpNorm<Eigen::Infinity>();
  }
  Eigen::MatrixXd fd(nf, nv);
  pipeline::Options popt = opt;
  popt.keep_tangent = false;
  const pipeline::WarmStart warm = pipeline::warm_start(base);
  const std::vector<double> f0 = read_functions(base, functions);
  // Steps: `fine_step` (1e-4) of the variable's range for the response and stability functions (their
  // truncation error at 1e-3 reaches 8e-5 on the stiffness scales, 1e-5 at 3e-4); 2e-3 for the structure-only
  // functions (the frequencies carry the dense eigen-solver's absolute error, about ε λ_max ≈ 2e-9 in ω²,
  // which a smaller step would amplify past 1e-5).
  pipeline::Options sopt;
  sopt.response = false;
  for (int k = 0; k < nv; ++k) {
    const auto& v = space.variables()[vars[k]];
    const double range = v.upper - v.lower;
    auto difference = [&](double h, const pipeline::Options& o, const pipeline::WarmStart* w) {
      std::vector<double> f[4];
      const double steps[4] = {2 * h, h, -h, -2 * h};
      for (int s = 0; s < 4; ++s) {
        Eigen::VectorXd Dp = D;
        Dp[v.index] += steps[s];
        const pipeline::Analysis a = pipeline::run(problem, Dp, o, w);
        f[s] = o.response ? read_functions(a, functions) : std::vector<double>{};
        if (!o.response)
          for (const auto& n : functions) {
            double val = std::nan("");
            if (n == "autorotation") val = a.autorotation_ratio;
            for (int i = 0; i < base.blade->basis.modes; ++i)
              if (n == "omega_" + base.blade->basis.labels[i])
                val = refined_frequency(a, base.blade->basis.index[i]);
            f[s].push_back(val);
          }
      }
      Eigen::VectorXd d(nf);
      for (int i = 0; i < nf; ++i) d[i] = (-f[0][i] + 8 * f[1][i] - 8 * f[2][i] + f[3][i]) / (12 * h);
      return d;
    };
    const Eigen::VectorXd fine = difference(fine_step * range, popt, &warm);
    const Eigen::VectorXd coarse = difference(structure_step * range, sopt, nullptr);
    for (int i = 0; i < nf; ++i) fd(i, k) = std::isfinite(coarse[i]) ? coarse[i] : fine[i];
  }
  Check out;
  for (int i = 0; i < nf; ++i) {
    // A function the variables do not move (the wind-tunnel shaft tilt, an input) has a zero
    // gradient: its differences are round-off (about 1e-13 of its size), so the floor is 1e-7 of its size.
    const double ref =
        std::max({fd.row(i).cwiseAbs().maxCoeff(), largest[i], 1e-7 * std::max(1.0, std::abs(f0[i]))});
    double fw = 0.0;
    int fk = 0;
    for (int k = 0; k < nv; ++k)
      if (std::abs(g(i, k) - fd(i, k)) > fw) fw = std::abs(g(i, k) - fd(i, k)), fk = k;
    out.table += functions[i] + ": " + std::to_string(fw / std::max(ref, 1e-300)) + " at " +
                 space.variables()[vars[fk]].name + " (direct " + std::to_string(g(i, fk)) + ", fd " +
                 std::to_string(fd(i, fk)) + ", largest " + std::to_string(ref) + ")\n";
    for (int k = 0; k < nv; ++k) {
      const double e = std::abs(g(i, k) - fd(i, k)) / std::max(ref, 1e-300);
      const double ea = std::abs(ga(i, k) - fd(i, k)) / std::max(ref, 1e-300);
      const double ead = std::abs(ga(i, k) - g(i, k)) / std::max(ref, 1e-300);
      EXPECT_TRUE(std::isfinite(ga(i, k))) << functions[i];
      if (ea > out.worst_adjoint) out.worst_adjoint = ea, out.worst_adjoint_function = functions[i];
      if (ead > out.adjoint_vs_direct)
        out.adjoint_vs_direct = ead, out.adjoint_vs_direct_function = functions[i];
      EXPECT_TRUE(std::isfinite(g(i, k))) << functions[i];
      if (e > out.worst)
        out.worst = e, out.worst_function = functions[i],
        out.worst_variable = space.variables()[vars[k]].name;
    }
  }
  return out;
}

// A seeded random interior design: each free variable uniform in the middle 60 % of its bounds.
Eigen::VectorXd random_interior(const input::CaseInput& c, unsigned seed) {
  const pipeline::Problem problem = pipeline::make_problem(c);
  const section::DesignSpace space(c, problem.section_model);
  std::mt19937 gen(seed);
  std::uniform_real_distribution<double> u(0.2, 0.8);
  Eigen::VectorXd x = space.x0();
  for (int i = 0; i < space.size(); ++i) {
    const auto& v = space.variables()[i];
    x[i] = v.lower + u(gen) * (v.upper - v.lower);
  }
  return space.full_design(x);
}

input::CaseInput read(const std::string& rel) {
  return input::read_case(test::source_path(rel));
}

// The requirement on both methods: direct and adjoint within 1e-5 of the differences, the adjoint
// within 1e-8 of the direct method, each relative to the function's largest entry.
void expect_agreement(const Check& r) {
  std::printf("direct: worst relative error %.2e (%s / %s)\n", r.worst, r.worst_function.c_str(),
              r.worst_variable.c_str());
  std::printf("adjoint: against the differences %.2e (%s), against direct %.2e (%s)\n", r.worst_adjoint,
              r.worst_adjoint_function.c_str(), r.adjoint_vs_direct, r.adjoint_vs_direct_function.c_str());
  EXPECT_LT(r.worst, 1e-5) << r.worst_function << " / " << r.worst_variable << "\n" << r.table;
  EXPECT_LT(r.worst_adjoint, 1e-5) << r.worst_adjoint_function;
  EXPECT_LT(r.adjoint_vs_direct, 1e-8) << r.adjoint_vs_direct_function;
}

}  // namespace

TEST(DirectSensitivity, GenericFunctionsAtTheInitialDesign) {
  const input::CaseInput c = read("cases/generic.toml");
  const Check r = check_direct(c, section::initial_design(c), {}, {}, true);
  expect_agreement(r);
}

TEST(DirectSensitivity, BoxBeamFunctionsAtTheInitialDesign) {
  const input::CaseInput c = read("cases/boxbeam.toml");
  const Check r = check_direct(c, section::initial_design(c), {}, {}, true);
  expect_agreement(r);
}

TEST(DirectSensitivity, GenericFunctionsAtARandomInteriorDesign) {
  const input::CaseInput c = read("cases/generic.toml");
  const Check r = check_direct(c, random_interior(c, 7), {}, {}, true);
  expect_agreement(r);
}

TEST(DirectSensitivity, BoxBeamFunctionsAtARandomInteriorDesign) {
  const input::CaseInput c = read("cases/boxbeam.toml");
  const Check r = check_direct(c, random_interior(c, 11), {}, {}, true);
  expect_agreement(r);
}

// Free-variable indices (all six per element free: 6 e + which).
const std::vector<int> kEightVariables = {0, 7, 14, 21, 28, 11, 24, 29};

TEST(DirectSensitivity, ArticulatedPreconedTwistedDreesWindTunnelCase) {
  const input::CaseInput c = test::articulated_case();
  // The articulated rotor's 1L root is a small function of these variables (largest entry 0.008): the
  // eigen-solution's round-off then limits the differences (1.5e-5 at 1e-4, 1.0e-5 at 3e-4, 5e-6 at
  // 5e-4 of the range), so the step is 5e-4 here; at 2e-3 the truncation error is 1e-4.
  const Check r = check_direct(c, section::initial_design(c), {}, kEightVariables, true, 5e-4);
  expect_agreement(r);
}

// The 50-element generic blade (300 variables) converges, and both methods' gradients pass
// the same check on a seeded random subset of 20 of its variables.
TEST(DirectSensitivity, FiftyElementGenericBladeOnARandomSubset) {
  // The code paths of the 5-element blades at ten times their size: under the sanitizer (memory
  // errors, not numbers) several minutes for nothing the other tests do not reach.
  if (kSanitized) GTEST_SKIP() << "the 5-element blades' code paths";
  const input::CaseInput c = read("cases/generic-fine.toml");
  const pipeline::Problem problem = pipeline::make_problem(c);
  const section::DesignSpace space(c, problem.section_model);
  ASSERT_EQ(space.size(), 300);
  std::mt19937 gen(2026);
  std::vector<int> all(300);
  for (int i = 0; i < 300; ++i) all[i] = i;
  std::shuffle(all.begin(), all.end(), gen);
  std::vector<int> subset(all.begin(), all.begin() + 20);
  std::sort(subset.begin(), subset.end());
  // The frequencies of the 50-element blade carry the assembly's round-off, about ε ‖K‖ ≈ 2e-11 in ω²
  // (the axial stiffness), so they are differenced at 1e-2 of the range (4th-order truncation below
  // 1e-7 there); the rest as on the 5-element blades.
  const Check r = check_direct(c, section::initial_design(c), {}, subset, true, 1e-4, 1e-2);
  expect_agreement(r);
}

// At a free-stream speed (flight.flight_speed) the hub-plane μ = V cos α_s moves with the trim's shaft
// tilt in the kernel, the Drees inflow and the trim equations: both methods' gradients, and those of
// the trim, pass the same check.
TEST(DirectSensitivity, FreeStreamSpeedWithDreesInflow) {
  input::CaseInput c = read("cases/generic.toml");
  c.flight->flight_speed = 0.32;
  c.aero->inflow = input::InflowModel::drees;
  const Check r = check_direct(c, section::initial_design(c), {}, kEightVariables, true);
  expect_agreement(r);
}

// Pitt–Peters dynamic inflow with every function, the multiblade roots with the inflow states among
// them (each mode's collective, cyclic and differential roots, and the three inflow roots): box beam at
// μ 0.3 and the articulated blade in wind-tunnel trim.
TEST(DirectSensitivity, BoxBeamMultibladeRootsWithPittPetersInflow) {
  input::CaseInput c = read("cases/boxbeam.toml");
  c.aero->inflow = input::InflowModel::pitt_peters;
  c.analysis.stability_coordinates = input::StabilityCoordinates::multiblade;
  const Check r = check_direct(c, section::initial_design(c), {}, kEightVariables, true);
  expect_agreement(r);
}

TEST(DirectSensitivity, ArticulatedMultibladeRootsWithPittPetersInflow) {
  input::CaseInput c = test::articulated_case();
  c.aero->inflow = input::InflowModel::pitt_peters;
  c.analysis.stability_coordinates = input::StabilityCoordinates::multiblade;
  const Check r = check_direct(c, section::initial_design(c), {}, kEightVariables, true, 5e-4);
  expect_agreement(r);
}

// Pitt–Peters dynamic inflow (response/inflow_equations.hpp): the response's 8 inflow unknowns, the mean
// ν₀ row in the momentum equation's place, the disk loads' design derivative and the blade's inflow at
// each azimuth in the hub loads. J, the six loads and the trim by both methods, box beam at μ 0.3.
TEST(DirectSensitivity, BoxBeamResponseWithPittPetersInflow) {
  input::CaseInput c = read("cases/boxbeam.toml");
  c.aero->inflow = input::InflowModel::pitt_peters;
  c.analysis.stability_coordinates = input::StabilityCoordinates::multiblade;
  const std::vector<std::string> f = {"objective", "Fx4",    "Fy4",     "Fz4",     "Mx4",       "My4",
                                      "Mz4",       "theta0", "theta1c", "theta1s", "shaft_tilt"};
  const Check r = check_direct(c, section::initial_design(c), f, kEightVariables, false);
  expect_agreement(r);
}

// The articulated, preconed, twisted blade in wind-tunnel trim with Pitt–Peters inflow.
TEST(DirectSensitivity, ArticulatedResponseWithPittPetersInflow) {
  input::CaseInput c = test::articulated_case();
  c.aero->inflow = input::InflowModel::pitt_peters;
  c.analysis.stability_coordinates = input::StabilityCoordinates::multiblade;
  const std::vector<std::string> f = {"objective", "Fx4", "Fy4",    "Fz4",     "Mx4",
                                      "My4",       "Mz4", "theta0", "theta1c", "theta1s"};
  const Check r = check_direct(c, section::initial_design(c), f, kEightVariables, false, 5e-4);
  expect_agreement(r);
}
