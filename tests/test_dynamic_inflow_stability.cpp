// Multiblade stability with Pitt–Peters inflow states (stability/dynamic_inflow.hpp) against the
// closed forms of a rigid flapping rotor in hover (tests/reference/pitt_peters_rigid_flap.hpp): the
// collective flap–λ₀ system (3 states), the cyclic flap–λₛ–λ_c system (6 × 6) and the quasi-steady
// limit M → 0, which is the static inflow result (effective Lock numbers). The blade is the
// near-rigid articulated blade of test_stability.cpp (zero hinge offset, stiff lag hinge).
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <numbers>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <fstream>
#include <sstream>

#include "cli_runner.hpp"
#include "reference/pitt_peters_rigid_flap.hpp"
#include "rotoropt/core/errors.hpp"
#include "rotoropt/pipeline/analysis.hpp"
#include "rotoropt/stability/dynamic_inflow.hpp"
#include "test_support.hpp"

using namespace rotoropt;
namespace ref = rotoropt_ref::pitt_peters_flap;

namespace {

constexpr double kPi = std::numbers::pi;

input::CaseInput rigid_blade(double nu, double theta0, double lambda) {
  auto c = test::uniform_case(5, 1.0, 100.0, 100.0, 100.0, 1e4, 0.005, 0.01, 0.0);
  c.rotor.root = input::RootType::articulated;
  c.rotor.flap_spring = (nu * nu - 1.0) / 3.0;
  c.rotor.lag_spring = 50.0;
  c.aero = input::AeroInput{};
  c.flight = input::FlightInput{0.0, std::nullopt};
  input::TrimInput t;
  t.type = input::TrimType::prescribed;
  t.theta0_deg = theta0 * 180.0 / kPi;
  t.theta1c_deg = t.theta1s_deg = t.shaft_tilt_deg = 0.0;
  t.inflow_ratio = lambda;
  c.trim = t;
  return c;
}

struct HoverCase {
  ref::HoverRotor h;
  double lambda = 0.0;
  pipeline::Analysis a;
};

HoverCase setup(double nu, double theta0) {
  HoverCase s;
  s.h.nu = nu, s.h.gamma = 5.5, s.h.a = 2.0 * kPi, s.h.sigma = 0.07, s.h.blades = 4, s.h.theta0 = theta0;
  s.lambda = ref::trim_inflow(s.h);
  s.a = pipeline::run(rigid_blade(nu, theta0, s.lambda), {true, false, false});
  return s;
}

stability::MultibladeResult inflow_stability(const HoverCase& s, double mass_scale, int steps = 64) {
  const stability::PerturbationModel pm(*s.a.blade, s.a.mesh, s.a.structure.modes, *s.a.response, 2);
  stability::InflowBase base = stability::inflow_base(*s.a.blade, *s.a.response);
  base.apparent_mass_scale = mass_scale;
  return stability::dynamic_inflow_stability(pm, base, {2, steps, 24}, 4);
}

// The largest relative distance from each closed-form root s to the nearest multiblade multiplier
// exp(s T_p) (the comparison free of the N_b/rev ambiguity of the exponents).
double worst_match(const stability::MultibladeResult& r, const std::vector<std::complex<double>>& roots) {
  double worst = 0.0;
  for (const auto& s : roots) {
    const std::complex<double> target = std::exp(s * r.period);
    double best = 1e300;
    for (int k = 0; k < r.multipliers.size(); ++k) best = std::min(best, std::abs(r.multipliers[k] - target));
    worst = std::max(worst, best / std::abs(target));
  }
  return worst;
}

}  // namespace

// The near-rigid blade differs from the rigid one by its coning (β₀ ≈ 0.03 at θ₀ = 4°: the disk load
// and its moment arm carry cos β₀ each, 1e-3) and its elastic flap mode (2e-3 in ν², test_idealized):
// hence 2e-3. The inflow moves the roots by far more: the collective 1F α from −γ/16 = −0.344 to
// −0.30, the regressive 1F α to −0.17.
TEST(DynamicInflowStability, RigidFlapInHoverMatchesTheCollectiveAndCyclicClosedForms) {
  for (double nu : {1.0, 1.1}) {
    const HoverCase s = setup(nu, 4.0 * kPi / 180.0);
    const stability::MultibladeResult r = inflow_stability(s, 1.0);
    const auto coll = ref::eigenvalues<3>(ref::collective_matrix(s.h));
    const auto cyc = ref::eigenvalues<6>(ref::cyclic_matrix(s.h));
    EXPECT_LT(worst_match(r, coll), 2e-3) << "nu " << nu;
    EXPECT_LT(worst_match(r, cyc), 2e-3) << "nu " << nu;
    // The classification: each named root is the closed-form root nearest in (α, ω).
    auto nearest = [](const std::vector<std::complex<double>>& roots, const stability::MultibladeRoot& x) {
      std::complex<double> best = roots[0];
      for (const auto& z : roots)
        if (std::abs(z - std::complex<double>(x.real, x.imag)) <
            std::abs(best - std::complex<double>(x.real, x.imag)))
          best = z;
      return best;
    };
    const std::pair<const char*, const char*> named[] = {{"1F", "collective"}, {"1F", "progressive"},
                                                         {"1F", "regressive"}, {"lambda0", "fixed"},
                                                         {"lambdas", "fixed"}, {"lambdac", "fixed"}};
    for (const auto& [label, type] : named) {
      const stability::MultibladeRoot* x = r.find(label, type);
      ASSERT_NE(x, nullptr) << label << " " << type;
      const bool collective = std::string(type) == "collective" || std::string(label) == "lambda0";
      const std::complex<double> z = nearest(collective ? coll : cyc, *x);
      EXPECT_NEAR(x->real, z.real(), 2e-3) << label << " " << type << " nu " << nu;
      EXPECT_NEAR(x->imag, z.imag(), 2e-3) << label << " " << type << " nu " << nu;
    }
    // The regressive and the two cyclic inflow roots are three different closed-form roots' members.
    EXPECT_GT(std::abs(r.find("1F", "regressive")->real - r.find("lambdas", "fixed")->real), 0.1);
  }
}

// The quasi-steady limit: with the apparent mass scaled by s the flap multipliers move as O(s); their
// Richardson extrapolation from s = 0.02 and 0.01 to s = 0 equals the static-inflow closed form (the
// effective Lock numbers γ₀*, γ₁* of the reference, R-8) within the near-rigid blade's 2e-3.
TEST(DynamicInflowStability, QuasiSteadyLimitIsTheStaticInflowResult) {
  const HoverCase s = setup(1.0, 4.0 * kPi / 180.0);
  const stability::MultibladeResult coarse = inflow_stability(s, 0.02), fine = inflow_stability(s, 0.01);
  auto nearest = [](const stability::MultibladeResult& r, std::complex<double> target) {
    std::complex<double> best = r.multipliers[0];
    for (int k = 0; k < r.multipliers.size(); ++k)
      if (std::abs(r.multipliers[k] - target) < std::abs(best - target)) best = r.multipliers[k];
    return best;
  };
  double worst = 0.0, worst_fine = 0.0;
  for (const auto& root : ref::quasi_steady_roots(s.h)) {
    const std::complex<double> target = std::exp(root * fine.period);
    const std::complex<double> a = nearest(coarse, target), b = nearest(fine, target);
    const std::complex<double> limit = 2.0 * b - a;  // e(s) = e₀ + k s at s = 0.02, 0.01
    worst = std::max(worst, std::abs(limit - target) / std::abs(target));
    worst_fine = std::max(worst_fine, std::abs(b - target) / std::abs(target));
  }
  std::printf("quasi-steady limit: s = 0.01 %.2e, extrapolated %.2e\n", worst_fine, worst);
  EXPECT_LT(worst, 2e-3);
  EXPECT_LT(worst_fine, 2e-2);
}

// The pipeline with dynamic inflow: the box beam at μ 0.3 trims with the inflow states, and the
// multiblade stage has every lag root and the three inflow roots; in hover the N_b/rev part of the
// base inflow vanishes, so the pipeline's stage equals the stage about the mean inflow alone.
TEST(DynamicInflowStability, PipelineRunsTheMultibladeStageWithTheInflowStates) {
  input::CaseInput c = input::read_case(test::source_path("cases/boxbeam.toml"));
  c.aero->inflow = input::InflowModel::pitt_peters;
  const pipeline::Analysis a = pipeline::run(c);
  ASSERT_TRUE(a.multiblade.has_value());
  const stability::MultibladeResult& r = *a.multiblade;
  EXPECT_EQ(r.fixed_labels.size(), 3u);
  for (const char* type : {"collective", "progressive", "regressive", "differential"})
    EXPECT_NE(r.find("1L", type), nullptr) << type;
  for (const char* f : {"lambda0", "lambdas", "lambdac"}) EXPECT_NE(r.find(f, "fixed"), nullptr) << f;
  for (const auto& root : r.roots) {
    EXPECT_TRUE(std::isfinite(root.real) && std::isfinite(root.imag));
    std::printf("  %-8s %-12s alpha %+.6f omega %+.6f\n", root.label.c_str(), root.multiblade.c_str(),
                root.real, root.imag);
  }
  for (const auto& root : a.stability->roots)
    std::printf("  blade frame %-4s alpha %+.6f omega %+.6f\n", root.label.c_str(), root.real, root.imag);
  // Every root is its own multiplier; the cyclic 1F roots, locked to 2/rev and 0/rev in the fixed
  // frame (real multipliers: the inflow coupling splits each pair), are at ω ± 1 of the rotating 1F.
  std::set<int> used;
  for (const auto& root : r.roots) EXPECT_TRUE(used.insert(root.eigen_index).second) << root.label;
  const double w1F = r.omega[1];
  ASSERT_EQ(r.labels[1], "1F");
  EXPECT_NEAR(r.find("1F", "progressive")->imag, w1F + 1.0, 0.2);  // the mode's 1.10/rev, the root's 1.02
  EXPECT_NEAR(r.find("1F", "regressive")->imag, w1F - 1.0, 0.2);
  EXPECT_NEAR(r.find("1F", "progressive")->imag - r.find("1F", "regressive")->imag, 2.0, 0.05);
}

namespace {
std::string boxbeam_text(const std::string& inflow_line, const std::string& analysis_line,
                         const std::string& file = "cases/boxbeam.toml") {
  std::ifstream in(test::source_path(file));
  std::stringstream ss;
  ss << in.rdbuf();
  std::string t = ss.str();
  t.replace(t.find("inflow = \"uniform\""), 18, inflow_line);
  if (!analysis_line.empty()) {
    const auto at = t.find("[analysis]\n");
    if (at == std::string::npos)
      t += "\n[analysis]\n" + analysis_line + "\n";
    else
      t.replace(at, 11, "[analysis]\n" + analysis_line + "\n");
  }
  return t;
}
}  // namespace

// `inflow = "pitt-peters"`: the multiblade stage is the default and "blade" is refused, naming the
// key; `analyze` reports the inflow states and the multiblade roots; `sensitivity` differentiates
// the multiblade roots with the inflow states (--check: against central differences).
TEST(DynamicInflowStability, InputAnalyzeAndSensitivity) {
  const std::string pp = "inflow = \"pitt-peters\"";
  EXPECT_EQ(input::parse_case(boxbeam_text(pp, ""), "pp.toml").analysis.stability_coordinates,
            input::StabilityCoordinates::multiblade);
  const std::string bad = boxbeam_text(pp, "stability_coordinates = \"blade\"");
  try {
    (void)input::parse_case(bad, "pp.toml");
    ADD_FAILURE() << "accepted stability_coordinates = \"blade\" with dynamic inflow";
  } catch (const InputError& e) {
    const auto line = std::count(bad.begin(), bad.begin() + bad.find("stability_coordinates"), '\n') + 1;
    EXPECT_EQ(std::string(e.what()),
              "pp.toml:" + std::to_string(line) +
                  ": analysis.stability_coordinates: must be \"multiblade\" with "
                  "aero.inflow = \"pitt-peters\" (the inflow states couple the blades)");
  }
  const auto dir = test::test_scratch("dynamic_inflow_");
  const auto path = dir / "pp.toml";
  { std::ofstream(path) << boxbeam_text(pp, ""); }
  const auto err = dir / "err.txt";
  const test::CliProcess js = test::run_cli("analyze " + path.string() + " --json -", err);
  ASSERT_EQ(js.status, 0) << js.err;
  const nlohmann::json j = nlohmann::json::parse(js.out);
  EXPECT_EQ(j["settings"]["inflow"], "pitt-peters");
  ASSERT_TRUE(j.contains("dynamic_inflow"));
  EXPECT_GT(j["dynamic_inflow"]["lambdac"].get<double>(), 0.0);  // more inflow over the tail
  int fixed = 0;
  for (const auto& r : j["stability_multiblade"]) fixed += r["multiblade"] == "fixed";
  EXPECT_EQ(fixed, 3);
  const auto case3 = dir / "pp3.toml";
  { std::ofstream(case3) << boxbeam_text(pp, "", "cases/boxbeam-case3.toml"); }
  for (const char* method : {"direct", "adjoint"}) {
    const test::CliProcess s = test::run_cli(
        std::string("sensitivity --method ") + method +
            " --check --functions objective,alpha_1L,alpha_1L_regressive,alpha_lambda0 --json - " +
            case3.string(),
        err);
    ASSERT_EQ(s.status, 0) << method << s.err;
    const nlohmann::json g = nlohmann::json::parse(s.out);
    EXPECT_EQ(g["functions"].size(), 4u) << s.out;
  }
}
