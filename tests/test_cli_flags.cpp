// The command line's flags: every unknown or misspelt option is named in one line (exit 2), with the
// closest known option, on every subcommand and before a missing required option; `--version`.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <regex>
#include <string>

#include "cli_runner.hpp"
#include "test_support.hpp"

namespace {

using Process = rotoropt::test::CliProcess;

std::filesystem::path scratch() {
  return rotoropt::test::test_scratch("rotoropt_flags_");
}

// A shell command (git, cmake) with its output.
Process shell(const std::string& command) {
  return rotoropt::test::run_shell(command, scratch() / "stderr");
}

Process cli(const std::string& args) {
  return rotoropt::test::run_cli(args, scratch() / "stderr");
}

std::string source(const char* path) {
  return rotoropt::test::source_path(path);
}

// The version of the top-level CMakeLists.txt's project() line, read here independently of the build.
std::string project_version() {
  std::ifstream in(source("CMakeLists.txt"));
  const std::string text((std::istreambuf_iterator<char>(in)), {});
  std::smatch m;
  if (!std::regex_search(text, m, std::regex(R"(project\(rotoropt VERSION ([0-9.]+))"))) return "";
  return m[1];
}

void expect_named(const std::string& args, const std::string& expected_line) {
  const Process r = cli(args);
  EXPECT_EQ(r.status, 2) << args << ": " << r.err;
  EXPECT_EQ(r.err, "error: " + expected_line + "\n") << args;
  EXPECT_TRUE(r.out.empty()) << args << ": " << r.out;
}

}  // namespace

// One misspelt option per subcommand: named, with the known option it is closest to.
TEST(CliFlags, EveryMisspeltOptionIsNamedWithTheClosestKnownOne) {
  const std::string generic = source("cases/generic.toml"), box3 = source("cases/boxbeam-case3.toml");
  expect_named("modes " + generic + " --cuont 20", "modes: unknown option --cuont (did you mean --count?)");
  expect_named("analyze " + generic + " --jsn -", "analyze: unknown option --jsn (did you mean --json?)");
  expect_named("analyze " + generic + " --no-stab",
               "analyze: unknown option --no-stab (did you mean --no-stability?)");
  expect_named("sensitivity " + generic + " --methdo adjoint",
               "sensitivity: unknown option --methdo (did you mean --method?)");
  expect_named("sensitivity " + generic + " --check --tolerence 1e-3",
               "sensitivity: unknown option --tolerence (did you mean --tolerance?)");
  expect_named("optimize " + box3 + " --out " + (scratch() / "run").string() + " --optimiser slsqp",
               "optimize: unknown option --optimiser (did you mean --optimizer?)");
  expect_named("report " + scratch().string() + " --ot " + (scratch() / "fig").string(),
               "report: unknown option --ot (did you mean --out?)");
  // The --name=value form, and the top level.
  expect_named("analyze " + generic + " --jsno=-", "analyze: unknown option --jsno (did you mean --json?)");
  expect_named("--verison", "rotoropt: unknown option --verison (did you mean --version?)");
  // Nothing close: named alone.
  expect_named("modes " + generic + " --frobnicate", "modes: unknown option --frobnicate");
  EXPECT_FALSE(std::filesystem::exists(scratch() / "run"));
  EXPECT_FALSE(std::filesystem::exists(scratch() / "fig"));
}

// A misspelt required option is named, not only the option found missing (CLI11 checks requirements
// before unknown options).
TEST(CliFlags, AMisspeltRequiredOptionIsNamedNotOnlyFoundMissing) {
  const std::string out = (scratch() / "run").string();
  expect_named("optimize " + source("cases/boxbeam-case3.toml") + " --ouput " + out,
               "optimize: unknown option --ouput (did you mean --out?)");
  expect_named("optimize " + source("cases/boxbeam-case3.toml") + " --out=" + out + " --resum",
               "optimize: unknown option --resum (did you mean --resume?)");
  EXPECT_FALSE(std::filesystem::exists(out));
  // Without a typo the missing option is still the message.
  const Process missing = cli("optimize " + source("cases/boxbeam-case3.toml"));
  EXPECT_EQ(missing.status, 2);
  EXPECT_NE(missing.err.find("--out"), std::string::npos) << missing.err;
  EXPECT_EQ(std::count(missing.err.begin(), missing.err.end(), '\n'), 1) << missing.err;
}

// Option values that begin with '-' are values, not options: the typo after them is the one named.
TEST(CliFlags, ValuesThatLookLikeOptionsAreNotNamed) {
  expect_named("modes " + source("cases/generic.toml") + " --elements -3 --json - --jsn x",
               "modes: unknown option --jsn (did you mean --json?)");
  const Process ok = cli("modes " + source("cases/generic.toml") + " --elements -3");
  EXPECT_EQ(ok.status, 2);
  EXPECT_EQ(ok.err.rfind("error: --elements: ", 0), 0u) << ok.err;  // the value's own check
}

// `rotoropt --version`: one line, the CMake project version and the commit the program was built from
// (git describe of the source tree when it is a git checkout, else "unknown").
TEST(CliFlags, VersionPrintsTheProjectVersionAndTheCommit) {
  const Process r = cli("--version");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(r.err.empty()) << r.err;
  const std::string version = project_version();
  ASSERT_FALSE(version.empty());
  std::smatch m;
  ASSERT_TRUE(std::regex_match(r.out, m, std::regex(R"(rotoropt ([0-9.]+) \(commit ([A-Za-z0-9._+-]+)\)\n)")))
      << r.out;
  EXPECT_EQ(m[1], version);
  const Process git = shell("git -C " + source(".") + " describe --always --abbrev=12");
  const Process top = shell("git -C " + source(".") + " rev-parse --show-toplevel");
  const bool checkout = git.status == 0 && top.status == 0 &&
                        std::filesystem::equivalent(top.out.substr(0, top.out.find('\n')), source("."));
  if (checkout)
    EXPECT_EQ(std::string(m[2]).rfind(git.out.substr(0, git.out.find('\n')), 0), 0u)
        << m[2] << " vs " << git.out;
  else
    EXPECT_EQ(m[2], "unknown");
}

// The version script outside a git checkout (a tarball's sources) writes "unknown", and a commit given
// at configure time (ROTOROPT_COMMIT) as it is.
TEST(CliFlags, VersionScriptFallsBackToUnknownOutsideGit) {
  if (shell("cmake --version").status != 0) GTEST_SKIP() << "no cmake on PATH";
  const auto dir = scratch();
  const auto tarball = dir / "sources";
  std::filesystem::create_directories(tarball);
  auto header = [&](const std::string& defines) {
    const auto out = dir / "version.hpp";
    std::filesystem::remove(out);
    const Process r = shell("cmake -DSOURCE_DIR=" + tarball.string() + " -DOUTPUT=" + out.string() +
                            " -DVERSION=9.8.7 -DGIT=git " + defines + " -P " + source("cmake/version.cmake"));
    EXPECT_EQ(r.status, 0) << r.err;
    std::ifstream in(out);
    return std::string((std::istreambuf_iterator<char>(in)), {});
  };
  // temp_directory_path() is not inside a git checkout on the machines the tests run on.
  if (shell("git -C " + tarball.string() + " rev-parse --show-toplevel").status == 0)
    GTEST_SKIP() << tarball << " is inside a git checkout";
  const std::string unknown = header("");
  EXPECT_NE(unknown.find("kVersion = \"9.8.7\""), std::string::npos) << unknown;
  EXPECT_NE(unknown.find("kCommit = \"unknown\""), std::string::npos) << unknown;
  const std::string given = header("-DCOMMIT=v0.1.0-release");
  EXPECT_NE(given.find("kCommit = \"v0.1.0-release\""), std::string::npos) << given;
}
