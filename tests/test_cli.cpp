// The command-line program: JSON keys other tools read, exit statuses, and no output on bad input.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>
#include <csignal>
#include <map>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <string>

#include "cli_runner.hpp"
#include "rotoropt/core/output.hpp"
#include "test_support.hpp"

namespace {

struct CliRun {
  int status;
  std::string out;
};

// Per-test scratch folder and stderr file (cli_runner.hpp).
std::filesystem::path scratch() {
  return rotoropt::test::test_scratch("rotoropt_cli_");
}

// `env`: variable assignments for the shell, e.g. "NAME=value" (empty: none).
CliRun run(const std::string& args, const std::string& env = "") {
  const rotoropt::test::CliProcess p = rotoropt::test::run_cli(args, scratch() / "stderr", env);
  return {p.status, p.out};
}

std::string stderr_text() {
  std::ifstream in(scratch() / "stderr");
  return std::string(std::istreambuf_iterator<char>(in), {});
}

}  // namespace

TEST(Cli, ModesJsonHasStableKeysAndAscendingFrequencies) {
  const CliRun r = run("modes " + rotoropt::test::source_path("cases/generic.toml") + " --json -");
  ASSERT_EQ(r.status, 0) << stderr_text();
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_TRUE(j.contains("frequencies"));
  ASSERT_GE(j["frequencies"].size(), 10u);
  double last = -1e9;
  for (const auto& f : j["frequencies"]) {
    EXPECT_TRUE(f["label"].is_string());
    EXPECT_GE(f["per_rev"].get<double>(), last);
    last = f["per_rev"].get<double>();
  }
  EXPECT_EQ(j["frequencies"][0]["label"], "1L");
  EXPECT_NEAR(j["autorotation_inertia_ratio"].get<double>(), 1.01, 1e-9);
  EXPECT_TRUE(j["autorotation_inertia"].is_number());
}

TEST(Cli, ElementsOptionRemeshes) {
  const CliRun r =
      run("modes " + rotoropt::test::source_path("cases/generic.toml") + " --elements 12 --json -");
  ASSERT_EQ(r.status, 0) << stderr_text();
  EXPECT_EQ(nlohmann::json::parse(r.out)["elements"], 12);
}

TEST(Cli, BadInputExitsTwoWithOneLineAndWritesNothing) {
  const auto dir = scratch();
  const auto bad = dir / "bad.toml", out = dir / "out.json";
  std::filesystem::remove(out);
  {
    std::ifstream in(rotoropt::test::source_path("cases/generic.toml"));
    std::string text((std::istreambuf_iterator<char>(in)), {});
    text.replace(text.find("EIy = 0.0108"), 12, "EIy = -0.0108");
    std::ofstream(bad) << text;
  }
  const CliRun r = run("modes " + bad.string() + " --json " + out.string());
  EXPECT_EQ(r.status, 2);
  const std::string err = stderr_text();
  EXPECT_NE(err.find("bad.toml"), std::string::npos) << err;
  EXPECT_NE(err.find("blade.properties.EIy"), std::string::npos) << err;
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
  EXPECT_FALSE(std::filesystem::exists(out));
  EXPECT_EQ(run("modes " + (dir / "missing.toml").string()).status, 2);
  EXPECT_EQ(run("modes").status, 2);
}

TEST(Cli, AnalyzeJsonHasTheKeysOtherToolsRead) {
  const CliRun r = run("analyze " + rotoropt::test::source_path("cases/generic.toml") + " --json -");
  ASSERT_EQ(r.status, 0) << stderr_text();
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_TRUE(j["converged"].get<bool>());
  for (const char* k : {"theta0_deg", "theta1c_deg", "theta1s_deg", "shaft_tilt_deg", "lateral_tilt_deg",
                        "inflow_ratio", "CT_over_sigma"})
    EXPECT_TRUE(j["trim"][k].is_number()) << k;
  for (const char* block : {"hub_loads_4p", "hub_loads_mean"})
    for (const char* k : {"Fx", "Fy", "Fz", "Mx", "My", "Mz"})
      EXPECT_TRUE(j[block][k].is_number()) << block << k;
  EXPECT_GT(j["objective"].get<double>(), 0.0);
  for (const char* k : {"w", "v", "phi"}) EXPECT_EQ(j["tip_response"][k].size(), 11u) << k;
  EXPECT_GE(j["frequencies"].size(), 10u);
  // C_T/σ of free flight balances C_W/σ = 0.07 within the shaft and lateral tilt.
  EXPECT_NEAR(j["trim"]["CT_over_sigma"].get<double>(), 0.07, 0.001);
}

TEST(Cli, AnalyzeThatCannotConvergeExitsThreeAndWritesNothing) {
  const auto dir = scratch();
  const auto path = dir / "one_iteration.toml", out = dir / "analyze.json";
  std::filesystem::remove(out);
  {
    std::ifstream in(rotoropt::test::source_path("cases/generic.toml"));
    std::string text((std::istreambuf_iterator<char>(in)), {});
    text += "max_iterations = 1\n";  // appended to [analysis], the last table
    std::ofstream(path) << text;
  }
  const CliRun r = run("analyze " + path.string() + " --json " + out.string());
  EXPECT_EQ(r.status, 3);
  const std::string err = stderr_text();
  EXPECT_NE(err.find("did not converge"), std::string::npos) << err;
  EXPECT_NE(err.find("residual"), std::string::npos) << err;
  EXPECT_EQ(err.find("nan"), std::string::npos) << err;
  EXPECT_FALSE(std::filesystem::exists(out));
}

// An unstable root is said in words: the box beam in hover has 2L at about +0.004/rev (docs/model.md),
// at mu 0.3 every root is stable. The text names exactly the roots whose alpha the JSON gives as > 0.
TEST(Cli, AnalyzeSaysWhichRootsAreUnstable) {
  const auto dir = scratch();
  std::ifstream in(rotoropt::test::source_path("cases/boxbeam.toml"));
  const std::string base((std::istreambuf_iterator<char>(in)), {});
  for (const char* mu : {"0.0", "0.3"}) {
    std::string text = base;
    const auto at = text.find("\nadvance_ratio = ");
    ASSERT_NE(at, std::string::npos);
    text.replace(at, text.find('\n', at + 1) - at, std::string("\nadvance_ratio = ") + mu);
    const auto path = dir / (std::string("mu_") + mu + ".toml"),
               json = dir / (std::string("mu_") + mu + ".json");
    std::ofstream(path) << text;
    const CliRun r = run("analyze " + path.string() + " --json " + json.string());
    ASSERT_EQ(r.status, 0) << stderr_text();
    std::ifstream jf(json);
    const auto j = nlohmann::json::parse(jf);
    int unstable = 0;
    for (const auto& root : j["stability"]) {
      const bool said =
          r.out.find("UNSTABLE: root " + root["label"].get<std::string>() + " ") != std::string::npos;
      EXPECT_EQ(said, root["real"].get<double>() > 0.0) << mu << " " << root["label"] << "\n" << r.out;
      unstable += root["real"].get<double>() > 0.0;
    }
    EXPECT_EQ(unstable > 0, std::string(mu) == "0.0") << r.out;
  }
}

TEST(Cli, AnalyzeReportsStabilityUnlessSwitchedOff) {
  const std::string path = rotoropt::test::source_path("cases/boxbeam.toml");
  const CliRun r = run("analyze " + path + " --json -");
  ASSERT_EQ(r.status, 0) << stderr_text();
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["stability"].size(), 6u);
  std::set<std::string> labels;
  for (const auto& s : j["stability"]) {
    labels.insert(s["label"].get<std::string>());
    const double a = s["real"], w = s["imag"], z = s["damping_ratio"];
    EXPECT_NEAR(z, -a / std::hypot(a, w), 1e-12);
  }
  for (const char* l : {"1L", "1F", "1T", "2L", "2F", "2T"}) EXPECT_TRUE(labels.count(l)) << l;
  const CliRun r2 = run("analyze " + path + " --no-stability --json -");
  ASSERT_EQ(r2.status, 0) << stderr_text();
  EXPECT_FALSE(nlohmann::json::parse(r2.out).contains("stability"));
}

// The readable summary names the response basis it used: a coarse mesh that has fewer modes of a
// family than requested shows it (one element: 2 lag, 2 flap, 2 torsion, 3 axial modes exist).
TEST(Cli, AnalyzeSummaryNamesTheResponseModes) {
  const std::string path = rotoropt::test::source_path("cases/generic.toml");
  const CliRun full = run("analyze " + path + " --no-stability");
  ASSERT_EQ(full.status, 0) << stderr_text();
  EXPECT_NE(full.out.find("12 response modes (1L 1F 2F 2L 1T 3F 3L 2T 3T 1A 2A 3A)"), std::string::npos)
      << full.out;
  const CliRun coarse = run("analyze " + path + " --elements 1 --no-stability");
  ASSERT_EQ(coarse.status, 0) << stderr_text();
  EXPECT_NE(coarse.out.find("9 response modes ("), std::string::npos) << coarse.out;
}

// Command-line flag errors have the program's one-line form, exit 2, and no value is silently ignored.
TEST(Cli, FlagErrorsAreOneLineAndNeverIgnored) {
  const std::string path = rotoropt::test::source_path("cases/generic.toml");
  for (const char* value : {"0", "-1", "nan", "100000", "1e3", "12x", "\"\""}) {
    const CliRun r = run("modes " + path + " --elements " + value);
    EXPECT_EQ(r.status, 2) << value;
    const std::string err = stderr_text();
    EXPECT_EQ(err.rfind("error: --elements: ", 0), 0u) << err;
    EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
    EXPECT_TRUE(r.out.empty()) << r.out;
  }
  const CliRun count = run("modes " + path + " --count 5");
  EXPECT_EQ(count.status, 2);
  EXPECT_EQ(stderr_text().rfind("error: --count: ", 0), 0u) << stderr_text();
  const CliRun unknown = run("modes " + path + " --no-such-flag");
  EXPECT_EQ(unknown.status, 2);
  const std::string err = stderr_text();
  EXPECT_EQ(err.rfind("error: ", 0), 0u) << err;
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
}

TEST(Cli, JsonDestinationIsCheckedBeforeTheRun) {
  const std::string path = rotoropt::test::source_path("cases/generic.toml");
  const auto dir = scratch();
  EXPECT_EQ(run("modes " + path + " --json " + (dir / "no_such_folder" / "x.json").string()).status, 2);
  EXPECT_NE(stderr_text().find("--json"), std::string::npos) << stderr_text();
  EXPECT_EQ(run("modes " + path + " --json " + dir.string()).status, 2);
  EXPECT_NE(stderr_text().find("is a folder"), std::string::npos) << stderr_text();
}

// Output hygiene: numbers far from 1 in scientific notation, no "-0", rigid-body modes labelled.
TEST(Output, NumbersFarFromOneUseScientificNotation) {
  EXPECT_EQ(rotoropt::format_number(1e300, 4), "1.0000e+300");
  EXPECT_EQ(rotoropt::format_number(-1e-300, 4), "-1.0000e-300");
  EXPECT_EQ(rotoropt::format_number(2.5e-5, 4), "2.5000e-05");
  EXPECT_EQ(rotoropt::format_number(12345678.0, 2), "1.23e+07");
  EXPECT_EQ(rotoropt::format_number(0.69897, 4), "0.6990");
  EXPECT_EQ(rotoropt::format_number(-4.0, 3), "-4.000");
  EXPECT_EQ(rotoropt::format_number(-0.0, 4), "0.0000");
  EXPECT_EQ(rotoropt::format_number(0.0, 4, 8), "  0.0000");
  // Never hundreds of digits.
  EXPECT_LT(rotoropt::format_number(-1.7e308, 5).size(), 16u);
}

TEST(Output, FractionsAreFixedPointWithoutNegativeZero) {
  EXPECT_EQ(rotoropt::format_fixed(5.4e-22, 3), "0.000");
  EXPECT_EQ(rotoropt::format_fixed(-2e-17, 3, 6), " 0.000");
  EXPECT_EQ(rotoropt::format_fixed(0.0007, 3), "0.001");
  EXPECT_EQ(rotoropt::format_fixed(0.9996, 3), "1.000");
  EXPECT_EQ(rotoropt::format_fixed(-0.25, 2), "-0.25");
}

TEST(Output, RigidAndDivergentModesAreLabelledNotPrintedAsNumbers) {
  EXPECT_EQ(rotoropt::format_frequency(0.0, 4), "rigid");
  EXPECT_EQ(rotoropt::format_frequency(-0.0, 4), "rigid");
  EXPECT_EQ(rotoropt::format_frequency(-3e-9, 4), "rigid");
  EXPECT_EQ(rotoropt::format_frequency(-1.0, 4), "divergent");
  EXPECT_EQ(rotoropt::format_frequency(0.6990, 4, 10), "    0.6990");
}

TEST(Cli, ModesTableHasNoNegativeOrSignedZeroFrequencies) {
  const CliRun r = run("modes " + rotoropt::test::source_path("cases/boxbeam.toml") + " --count 20");
  ASSERT_EQ(r.status, 0) << stderr_text();
  EXPECT_EQ(r.out.find("-0.0"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find(" -"), std::string::npos) << r.out;
  const CliRun j = run("modes " + rotoropt::test::source_path("cases/boxbeam.toml") + " --json -");
  ASSERT_EQ(j.status, 0);
  const auto parsed = nlohmann::json::parse(j.out);  // a named value: the loop must not outlive it
  for (const auto& f : parsed["frequencies"]) {
    EXPECT_EQ(f["kind"], "elastic");
    EXPECT_GT(f["per_rev"].get<double>(), 0.0);
  }
}

namespace {

// The box beam with 4 free variables (m_ns and t_b on elements 2 and 4), in the test's scratch folder.
std::string few_variables_case() {
  const auto path = scratch() / "boxbeam_4dv.toml";
  std::ifstream in(rotoropt::test::source_path("cases/boxbeam.toml"));
  std::string text((std::istreambuf_iterator<char>(in)), {});
  text += "\n[design_variables]\nnames = [\"m_ns\", \"t_b\"]\nelements = [2, 4]\n";
  std::ofstream(path) << text;
  return path.string();
}

}  // namespace

TEST(CliSensitivity, JsonHasTheKeysTheOptimizerReads) {
  const CliRun r =
      run("sensitivity " + few_variables_case() +
          " --method fd --functions objective,Fz4,theta0,omega_1F,autorotation,alpha_1L --json -");
  ASSERT_EQ(r.status, 0) << stderr_text();
  const auto j = nlohmann::json::parse(r.out);
  const std::vector<std::string> names = {"m_ns[2]", "t_b[2]", "m_ns[4]", "t_b[4]"};
  EXPECT_EQ(j["design_variables"].get<std::vector<std::string>>(), names);
  ASSERT_EQ(j["functions"].size(), 6u);
  for (const char* f : {"objective", "Fz4", "theta0", "omega_1F", "autorotation", "alpha_1L"}) {
    ASSERT_TRUE(j["functions"].contains(f)) << f;
    EXPECT_TRUE(j["functions"][f]["value"].is_number()) << f;
    ASSERT_EQ(j["functions"][f]["gradient"].size(), 4u) << f;
  }
  // The autorotational inertia grows with the non-structural mass (Eq. 6), more so outboard.
  const auto& da = j["functions"]["autorotation"]["gradient"];
  EXPECT_GT(da[2].get<double>(), da[0].get<double>());
  EXPECT_GT(da[0].get<double>(), 0.0);
  EXPECT_NEAR(j["functions"]["autorotation"]["value"].get<double>(), 1.01, 1e-9);
  for (const char* k : {"analysis", "sensitivity", "total"}) EXPECT_TRUE(j["timing_s"][k].is_number()) << k;
  EXPECT_EQ(j["method"], "fd");
  // The baseline, its re-convergence to the finite differences' tolerance, and one per variable.
  EXPECT_EQ(j["analyses"], 6);
}

TEST(CliSensitivity, TableShowsTheLargestGradientEntriesByName) {
  const CliRun r = run("sensitivity " + few_variables_case() + " --method fd --functions objective,theta0");
  ASSERT_EQ(r.status, 0) << stderr_text();
  EXPECT_NE(r.out.find("objective"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("t_b[4]"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("nan"), std::string::npos) << r.out;
}

// The check machinery itself, independent of the direct method: forward differences agree with
// central ones to their truncation error (up to about 1e-2 of the largest entry at the default step:
// omega_3T along t_b[4]).
TEST(CliSensitivity, CheckComparesTheMethodWithCentralDifferences) {
  const std::string path = few_variables_case();
  const CliRun ok = run("sensitivity " + path + " --method fd --check --tolerance 5e-2 --json -");
  ASSERT_EQ(ok.status, 0) << stderr_text();
  const auto j = nlohmann::json::parse(ok.out);
  EXPECT_TRUE(j["check"]["passed"].get<bool>());
  EXPECT_EQ(j["check"]["reference"], "fd-central");
  // Central differences on a ladder of steps per variable (docs/sensitivity.md, "Check mode"): a pair
  // of analyses per rung tried, at least three rungs and at most the seven of the ladder, 4 variables.
  const int analyses = j["check"]["analyses"].get<int>();
  EXPECT_EQ(analyses % 2, 0);
  EXPECT_GE(analyses, 2 * 3 * 4);
  EXPECT_LE(analyses, 2 * 7 * 4);
  for (const auto& [name, f] : j["check"]["functions"].items()) {
    EXPECT_LE(f["worst_relative_error"].get<double>(), 5e-2) << name;
    EXPECT_TRUE(f["variable"].is_string()) << name;
    EXPECT_GT(f["step"].get<double>(), 0.0) << name;
    EXPECT_GE(f["noise"].get<double>(), 0.0) << name;
  }
  const CliRun bad =
      run("sensitivity " + path + " --method fd --check --tolerance 5e-2 --functions objective,Fx4",
          "ROTOROPT_TEST_PERTURB_GRADIENT=objective:0.2");
  EXPECT_EQ(bad.status, 6);  // a failed check (not 1, a bug)
  const std::string err = stderr_text();
  EXPECT_EQ(err.rfind("error: --check: 1 of 2 functions disagree", 0), 0u) << err;
  EXPECT_NE(err.find("objective"), std::string::npos) << err;
  EXPECT_EQ(err.find("Fx4"), std::string::npos) << err;
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
  EXPECT_NE(bad.out.find("FAILED"), std::string::npos) << bad.out;
  // The result is still written, with the failed check in it.
  const auto out = scratch() / "check.json";
  std::filesystem::remove(out);
  EXPECT_EQ(run("sensitivity " + path +
                    " --method fd --check --tolerance 5e-2 --functions objective --json " + out.string(),
                "ROTOROPT_TEST_PERTURB_GRADIENT=objective:0.2")
                .status,
            6);
  std::ifstream in(out);
  ASSERT_TRUE(in.good());
  const auto written = nlohmann::json::parse(in);
  EXPECT_FALSE(written["check"]["passed"].get<bool>());
  EXPECT_FALSE(written["check"]["functions"]["objective"]["passed"].get<bool>());
}

// `--check` as users run it: direct against fd-central, within the default tolerance 1e-4.
TEST(CliSensitivity, CheckPassesForTheDirectMethod) {
  const CliRun r = run("sensitivity " + few_variables_case() + " --check --json -");
  const std::string err = stderr_text();
  ASSERT_EQ(r.status, 0) << err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["method"], "direct");
  EXPECT_TRUE(j["check"]["passed"].get<bool>());
  EXPECT_EQ(j["check"]["tolerance"], 1e-4);
  EXPECT_TRUE(j["check"]["functions"].contains("alpha_1L"));
  for (const auto& [name, f] : j["check"]["functions"].items())
    EXPECT_LE(f["worst_relative_error"].get<double>(), 1e-4) << name;
}

// A gradient perturbed on purpose (test-only hook) makes --check fail, naming the function.
TEST(CliSensitivity, CheckFailsForAPerturbedDirectGradient) {
  const CliRun r =
      run("sensitivity " + few_variables_case() + " --check --functions objective,alpha_1L,theta0",
          "ROTOROPT_TEST_PERTURB_GRADIENT=alpha_1L:1e-3");
  const std::string err = stderr_text();
  EXPECT_EQ(r.status, 6);
  EXPECT_EQ(err.rfind("error: --check: 1 of 3 functions disagree", 0), 0u) << err;
  EXPECT_NE(err.find("alpha_1L"), std::string::npos) << err;
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
}

// The rotating frequencies of an articulated, twisted, offset blade with Drees inflow and wind-tunnel
// trim: their central differences drown in the eigen-solution's round-off at a fixed small step
// (3e-3 of omega_1L's largest entry), so the check chooses its step per function and per variable and
// passes within the noise it estimates there; a gradient off by 1e-3 of its largest entry still fails,
// and the failing entries carry the step used and the noise estimated.
TEST(CliSensitivity, CheckChoosesItsStepPerEntryAndStillFailsAPerturbedGradient) {
  const std::string path = rotoropt::test::source_path("tests/golden/articulated.toml");
  const std::string args = "sensitivity " + path + " --check --functions omega_1L,omega_1F,omega_2F,omega_2L";
  const CliRun ok = run(args + " --json -");
  ASSERT_EQ(ok.status, 0) << stderr_text();
  const auto j = nlohmann::json::parse(ok.out);
  EXPECT_TRUE(j["check"]["passed"].get<bool>());
  EXPECT_EQ(j["check"]["tolerance"], 1e-4);
  for (const auto& [name, f] : j["check"]["functions"].items()) {
    EXPECT_TRUE(f["passed"].get<bool>()) << name;
    EXPECT_EQ(f["steps"].size(), j["design_variables"].size()) << name;
    EXPECT_EQ(f["noise_estimates"].size(), j["design_variables"].size()) << name;
    EXPECT_TRUE(f["failed_entries"].empty()) << name;
  }

  const auto out = scratch() / "articulated_check.json";
  std::filesystem::remove(out);
  const CliRun bad = run(args + " --json " + out.string(), "ROTOROPT_TEST_PERTURB_GRADIENT=omega_1L:1e-3");
  EXPECT_EQ(bad.status, 6);  // a failed check (not 1, a bug)
  const std::string err = stderr_text();
  EXPECT_EQ(err.rfind("error: --check: 1 of 4 functions disagree", 0), 0u) << err;
  EXPECT_NE(err.find("omega_1L"), std::string::npos) << err;
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
  std::ifstream in(out);
  ASSERT_TRUE(in.good());
  const auto written = nlohmann::json::parse(in);
  const auto& f = written["check"]["functions"];
  EXPECT_FALSE(f["omega_1L"]["passed"].get<bool>());
  ASSERT_FALSE(f["omega_1L"]["failed_entries"].empty());
  for (const auto& e : f["omega_1L"]["failed_entries"]) {
    EXPECT_GT(e["step"].get<double>(), 0.0);
    // Failed beyond the tolerance and beyond the noise estimated at that step.
    EXPECT_GT(e["relative_error"].get<double>(), 1e-4);
    EXPECT_GT(std::abs(e["gradient"].get<double>() - e["reference"].get<double>()), e["noise"].get<double>());
  }
  for (const char* g : {"omega_1F", "omega_2F", "omega_2L"}) EXPECT_TRUE(f[g]["passed"].get<bool>()) << g;
}

TEST(CliSensitivity, BadFlagsExitTwoWithOneLineNamingTheFlag) {
  const std::string path = few_variables_case();
  auto expect_bad = [&](const std::string& args, const std::string& start, const std::string& has = "") {
    const CliRun r = run("sensitivity " + path + " " + args);
    EXPECT_EQ(r.status, 2) << args;
    const std::string err = stderr_text();
    EXPECT_EQ(err.rfind(start, 0), 0u) << args << ": " << err;
    EXPECT_NE(err.find(has), std::string::npos) << args << ": " << err;
    EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << args << ": " << err;
    EXPECT_TRUE(r.out.empty()) << args << ": " << r.out;
  };
  expect_bad("--method adjoints", "error: --method: ", "'adjoints'");
  expect_bad("--method fd --functions objective,xyz",
             "error: sensitivity: --functions: ", "unknown function 'xyz'");
  expect_bad("--method fd --functions objective,,Fx4", "error: --functions: ");
  expect_bad("--method fd --functions objective,objective", "error: sensitivity: --functions: ", "twice");
  for (const char* t : {"0", "-1e-4", "nan", "inf", "abc", "1e-4x", "2"})
    expect_bad(std::string("--check --tolerance ") + t, "error: --tolerance: ");
  for (const char* h : {"0", "-1e-4", "nan", "0.5", "x"})
    expect_bad(std::string("--method fd --step ") + h, "error: --step: ");
  expect_bad("--method fd-central --check", "error: --check: ");
  // Values that would be ignored.
  expect_bad("--method fd --tolerance 1e-3", "error: --tolerance: ", "only with --check");
  expect_bad("--step 1e-3", "error: --step: ", "only by finite differences");
  expect_bad("--method adjoint --step 1e-3", "error: --step: ", "only by finite differences");
  expect_bad("--method auto --step 1e-3", "error: --step: ", "only by finite differences");
}

// The adjoint method through the CLI: --check against central differences passes, and its JSON equals
// the direct method's to round-off; auto names the method it chose.
TEST(CliSensitivity, AdjointAndAutoMethods) {
  const std::string path = few_variables_case();
  const CliRun adj = run("sensitivity " + path + " --method adjoint --check --json -");
  ASSERT_EQ(adj.status, 0) << stderr_text();
  const auto ja = nlohmann::json::parse(adj.out);
  EXPECT_EQ(ja["method"], "adjoint");
  EXPECT_TRUE(ja["check"]["passed"].get<bool>());
  const CliRun dir = run("sensitivity " + path + " --json -");
  ASSERT_EQ(dir.status, 0) << stderr_text();
  const auto jd = nlohmann::json::parse(dir.out);
  for (const auto& [name, f] : jd["functions"].items()) {
    const auto gd = f["gradient"].get<std::vector<double>>();
    const auto ga = ja["functions"][name]["gradient"].get<std::vector<double>>();
    ASSERT_EQ(ga.size(), gd.size()) << name;
    double largest = 0.0;
    for (double v : gd) largest = std::max(largest, std::abs(v));
    for (std::size_t k = 0; k < gd.size(); ++k) EXPECT_LE(std::abs(ga[k] - gd[k]), 1e-8 * largest) << name;
  }
  const CliRun aut = run("sensitivity " + path + " --method auto --functions objective --json -");
  ASSERT_EQ(aut.status, 0) << stderr_text();
  const auto ju = nlohmann::json::parse(aut.out);
  const std::string used = ju["method"];
  EXPECT_TRUE(used == "adjoint" || used == "direct") << used;
  EXPECT_EQ(ju["method_reason"].get<std::string>().rfind("auto: " + used, 0), 0u) << ju["method_reason"];
}

// ---------------------------------------------------------------------------------------------
// rotoropt optimize (docs/optimization.md)

namespace {

// A shipped optimization case with extra TOML appended (or keys replaced by the test), in scratch.
std::string optimization_case(const std::string& shipped, const std::string& replace_from = "",
                              const std::string& replace_to = "") {
  std::ifstream in(rotoropt::test::source_path(shipped));
  std::string text((std::istreambuf_iterator<char>(in)), {});
  if (!replace_from.empty()) {
    const auto at = text.find(replace_from);
    EXPECT_NE(at, std::string::npos) << replace_from;
    if (at != std::string::npos) text.replace(at, replace_from.size(), replace_to);
  }
  const auto path = scratch() / std::filesystem::path(shipped).filename();
  std::ofstream(path) << text;
  return path.string();
}

nlohmann::json read_json(const std::filesystem::path& p) {
  std::ifstream in(p);
  return nlohmann::json::parse(in);
}

}  // namespace

// Box-beam case 2 converges from the paper's initial design, and its optimum.toml, analysed again by
// `modes` and `analyze`, satisfies every frequency window, the autorotation bound and the side
// constraints, with the objective the optimizer reported.
TEST(CliOptimize, BoxBeamCase2ConvergesToAFeasibleOptimum) {
#if defined(ROTOROPT_SANITIZED)
  // The sanitizer looks for memory errors: KilledRunResumesToTheSameOptimum runs twelve iterations of
  // the same case through the same code, and IterationLimitHasItsExitStatus the report.
  GTEST_SKIP() << "the code paths of KilledRunResumesToTheSameOptimum";
#endif
  const std::string path = optimization_case("cases/boxbeam-case2.toml");
  const auto out = scratch() / "run";
  std::filesystem::remove_all(out);
  const CliRun r = run("optimize " + path + " --out " + out.string());
  ASSERT_EQ(r.status, 0) << stderr_text() << r.out;
  EXPECT_NE(r.out.find("iter"), std::string::npos) << r.out;
  const auto h = read_json(out / "history.json");
  EXPECT_EQ(h["status"], "converged");
  EXPECT_LT(h["optimum"]["objective"].get<double>(), 0.9 * h["initial"]["objective"].get<double>());
  const auto x = h["x"].get<std::vector<double>>(), lo = h["lower"].get<std::vector<double>>(),
             hi = h["upper"].get<std::vector<double>>();
  for (std::size_t i = 0; i < x.size(); ++i) {
    EXPECT_GE(x[i], lo[i]) << i;
    EXPECT_LE(x[i], hi[i]) << i;
  }
  const std::string optimum = (out / "optimum.toml").string();
  const CliRun m = run("modes " + optimum + " --json -");
  ASSERT_EQ(m.status, 0) << stderr_text();
  const auto jm = nlohmann::json::parse(m.out);
  std::map<std::string, double> w;
  for (const auto& f : jm["frequencies"]) w[f["label"]] = f["per_rev"];
  EXPECT_GE(w["1L"], 0.60);
  EXPECT_LE(w["1L"], 0.80);
  EXPECT_GE(w["1F"], 1.08);
  EXPECT_LE(w["1F"], 1.18);
  EXPECT_GE(w["1T"], 2.50);
  EXPECT_LE(w["1T"], 6.50);
  EXPECT_GE(jm["autorotation_inertia_ratio"].get<double>(), 0.90);
  const CliRun a = run("analyze " + optimum + " --no-stability --json -");
  ASSERT_EQ(a.status, 0) << stderr_text();
  EXPECT_NEAR(nlohmann::json::parse(a.out)["objective"].get<double>(),
              h["optimum"]["objective"].get<double>(), 1e-9 * h["optimum"]["objective"].get<double>());
}

// A run killed with SIGKILL after its 7th analysis, then resumed, reaches the end point of an
// uninterrupted run bit for bit; the recorder refuses to be overwritten without --resume.
TEST(CliOptimize, KilledRunResumesToTheSameOptimum) {
  // Twelve iterations: the replay and what follows it, at a third of the whole run's cost.
  const std::string path =
      optimization_case("cases/boxbeam-case2.toml", "max_iterations = 40", "max_iterations = 12");
  const auto full = scratch() / "full", killed = scratch() / "killed";
  std::filesystem::remove_all(full);
  std::filesystem::remove_all(killed);
  ASSERT_EQ(run("optimize " + path + " --out " + full.string()).status, 4) << stderr_text();
  const CliRun k =
      run("optimize " + path + " --out " + killed.string(), "ROTOROPT_TEST_KILL_AFTER_ANALYSES=7");
  EXPECT_EQ(k.status, 128 + SIGKILL);  // the shell reports the signal
  EXPECT_FALSE(std::filesystem::exists(killed / "optimum.toml"));
  const CliRun again = run("optimize " + path + " --out " + killed.string());
  EXPECT_EQ(again.status, 2);
  EXPECT_NE(stderr_text().find("pass --resume"), std::string::npos) << stderr_text();
  const CliRun res = run("optimize " + path + " --out " + killed.string() + " --resume");
  ASSERT_EQ(res.status, 4) << stderr_text();  // the same iteration limit
  EXPECT_NE(res.out.find("7 recorded analyses to replay"), std::string::npos) << res.out;
  const auto a = read_json(full / "history.json"), b = read_json(killed / "history.json");
  EXPECT_EQ(a["x"].get<std::vector<double>>(), b["x"].get<std::vector<double>>());
  EXPECT_EQ(a["optimum"]["objective"].get<double>(), b["optimum"]["objective"].get<double>());
  EXPECT_EQ(b["counts"]["replayed"], 7);
  // --resume with the database of another case.
  const std::string other = optimization_case("cases/boxbeam-case1.toml");
  const CliRun wrong = run("optimize " + other + " --out " + killed.string() + " --resume");
  EXPECT_EQ(wrong.status, 2);
  EXPECT_NE(stderr_text().find("case key"), std::string::npos) << stderr_text();
}

// IPOPT's module (opened at run time, only for --optimizer ipopt) missing: one line, exit 2, nothing
// written; the other optimizers do not need it.
TEST(CliOptimize, MissingIpoptModuleIsNamedBeforeTheRun) {
  const auto out = scratch() / "no-ipopt";
  std::filesystem::remove_all(out);
  const std::string path = rotoropt::test::source_path("cases/boxbeam-case2.toml");
  const CliRun r = run("optimize " + path + " --out " + out.string() + " --optimizer ipopt",
                       "ROTOROPT_IPOPT_PLUGIN=/nonexistent/librotoropt_ipopt.so");
  EXPECT_EQ(r.status, 2);
  const std::string err = stderr_text();
  EXPECT_NE(err.find("optimizer ipopt: librotoropt_ipopt.so cannot be opened (/nonexistent/"),
            std::string::npos)
      << err;
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
  EXPECT_TRUE(r.out.empty()) << r.out;
  EXPECT_FALSE(std::filesystem::exists(out));
}

TEST(CliOptimize, IterationLimitHasItsExitStatus) {
  const std::string path =
      optimization_case("cases/boxbeam-case2.toml", "max_iterations = 40", "max_iterations = 2");
  const auto out = scratch() / "limit";
  std::filesystem::remove_all(out);
  const CliRun r = run("optimize " + path + " --out " + out.string());
  EXPECT_EQ(r.status, 4) << stderr_text() << r.out;
  EXPECT_EQ(read_json(out / "history.json")["status"], "iteration limit");
  // The report of the run (figures by the system Python; tests/python checks them in a browser): the
  // data it draws from has every iteration, with the recorder's times.
  const CliRun rep = run("report " + out.string());
  ASSERT_EQ(rep.status, 0) << stderr_text() << rep.out;
  const auto data = read_json(out / "report" / "data.json");
  const auto history = read_json(out / "history.json");
  ASSERT_EQ(data["runs"].size(), 1u);
  EXPECT_EQ(data["runs"][0]["iterations"].size(), history["iterations"].size());
  double seconds = 0.0;
  for (const auto& it : data["runs"][0]["iterations"])
    seconds += it["analysis_s"].get<double>() + it["sensitivity_s"].get<double>();
  EXPECT_GT(seconds, 0.0);
  EXPECT_LE(seconds, history["timing_s"]["total"].get<double>());
  for (const char* f : {"index.html", "objective_history.png", "hub_loads_4p.svg", "design_variables.png"})
    EXPECT_TRUE(std::filesystem::exists(out / "report" / f)) << f;
  // Bad input: one line, exit 2, nothing written.
  const CliRun missing = run("report " + (scratch() / "no-such-run").string());
  EXPECT_EQ(missing.status, 2);
  EXPECT_NE(stderr_text().find("not a directory"), std::string::npos) << stderr_text();
  const CliRun several = run("report " + out.string() + " " + out.string());
  EXPECT_EQ(several.status, 2);
  EXPECT_NE(stderr_text().find("--out: needed with several runs"), std::string::npos) << stderr_text();
}

// Bad problem definitions: exit 2, one line naming the key, nothing written.
TEST(CliOptimize, BadProblemDefinitionsNameTheKey) {
  auto expect_bad = [&](const std::string& path, const std::string& has) {
    const auto out = scratch() / "bad";
    std::filesystem::remove_all(out);
    const CliRun r = run("optimize " + path + " --out " + out.string());
    EXPECT_EQ(r.status, 2) << path;
    const std::string err = stderr_text();
    EXPECT_NE(err.find(has), std::string::npos) << err;
    EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
    EXPECT_FALSE(std::filesystem::exists(out / "optimum.toml"));
    EXPECT_FALSE(std::filesystem::exists(out / "history.json"));
  };
  expect_bad(optimization_case("cases/boxbeam-case3.toml", "roots = [\"1L\", \"1F\", \"1T\"]",
                               "roots = [\"1L\", \"7F\", \"1T\"]"),
             "optimization.stability.roots[1]: the Floquet stage has no root 7F");
  expect_bad(optimization_case("cases/boxbeam-case2.toml", "1F = [1.08, 1.18]", "1F = [1.18, 1.08]"),
             "optimization.frequencies.1F: lower bound 1.18 must be below the upper bound 1.08");
  expect_bad(optimization_case("cases/boxbeam-case2.toml", "1T = [2.50, 6.50]", "5T = [2.50, 6.50]"),
             "optimization.frequencies.5T: the response basis has no mode 5T");
  expect_bad(optimization_case("cases/boxbeam-case2.toml", "optimizer = \"slsqp\"", "optimizer = \"conmin\""),
             "optimization.optimizer: unknown value \"conmin\"");
  expect_bad(optimization_case("cases/boxbeam-case2.toml", "1F = [1.08, 1.18]", "1Q = [1.08, 1.18]"),
             "\"1Q\" is not a mode label");
  const CliRun r = run("optimize " + rotoropt::test::source_path("cases/boxbeam.toml") + " --out " +
                       (scratch() / "none").string());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(stderr_text().find("optimization: missing table"), std::string::npos) << stderr_text();
}
