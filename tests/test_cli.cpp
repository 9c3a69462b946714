// The command-line program: JSON keys other tools read, exit statuses, and no output on bad input.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "test_support.hpp"

namespace {

struct CliRun {
  int status;
  std::string out;
};

CliRun run(const std::string& args) {
  const std::string cmd = std::string(ROTOROPT_CLI) + " " + args + " 2>/tmp/rotoropt_test_stderr";
  CliRun r{-1, {}};
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return r;
  char buf[4096];
  std::size_t n;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) r.out.append(buf, n);
  const int st = pclose(p);
  r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}

std::string stderr_text() {
  std::ifstream in("/tmp/rotoropt_test_stderr");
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
  const auto dir = std::filesystem::temp_directory_path() / "rotoropt_cli_test";
  std::filesystem::create_directories(dir);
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
