// Running the command-line program from a test: its exit status, standard output and standard error.
// One runner for every CLI test (stderr goes to a per-test scratch file, so that tests running in
// parallel under ctest -j do not share files).
#pragma once

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

namespace rotoropt::test {

struct CliProcess {
  int status = -1;  // the exit status; -1: not started or killed by a signal
  std::string out, err;
};

// A scratch folder for the running test: <tmp>/<prefix><test name>_<pid>, created.
inline std::filesystem::path test_scratch(const std::string& prefix) {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const std::string name = info ? info->name() : "setup";
  const auto dir =
      std::filesystem::temp_directory_path() / (prefix + name + "_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  return dir;
}

inline std::string file_text(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

// A shell command; its stderr is kept in `err_file` as well as in the result.
inline CliProcess run_shell(const std::string& command, const std::filesystem::path& err_file) {
  CliProcess r;
  FILE* p = popen((command + " 2>" + err_file.string()).c_str(), "r");
  if (!p) return r;
  char buf[4096];
  std::size_t n;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) r.out.append(buf, n);
  const int st = pclose(p);
  r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  r.err = file_text(err_file);
  return r;
}

// `rotoropt ARGS`; `env`: variable assignments for the shell, e.g. "NAME=value" (empty: none).
inline CliProcess run_cli(const std::string& args, const std::filesystem::path& err_file,
                          const std::string& env = "") {
  return run_shell((env.empty() ? "" : env + " ") + std::string(ROTOROPT_CLI) + " " + args, err_file);
}

}  // namespace rotoropt::test
