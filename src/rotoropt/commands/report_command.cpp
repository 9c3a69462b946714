#include <fmt/format.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <filesystem>
#include <ostream>
#include <stdexcept>

#include "rotoropt/commands/commands.hpp"
#include "rotoropt/core/errors.hpp"
#include "rotoropt/core/output.hpp"
#include "rotoropt/report/figures_py.hpp"  // kFiguresPy: report/figures.py, embedded at build time
#include "rotoropt/report/report_data.hpp"

extern char** environ;

namespace rotoropt::commands {

namespace {

namespace fs = std::filesystem;

// Runs `argv` (argv[0] an absolute path) and returns its exit status; -1 if it could not be started,
// 128 + the signal if a signal ended it.
int run_program(const std::vector<std::string>& args) {
  std::vector<char*> argv;
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  pid_t pid = 0;
  if (posix_spawn(&pid, argv[0], nullptr, nullptr, argv.data(), environ) != 0) return -1;
  int status = 0;
  while (waitpid(pid, &status, 0) < 0)
    if (errno != EINTR) return -1;
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  return WIFSIGNALED(status) ? 128 + WTERMSIG(status) : -1;
}

}  // namespace

std::string report_python() {
  const char* env = std::getenv("ROTOROPT_PYTHON");
  return env && *env ? env : "/usr/bin/python3";
}

int report(const std::vector<std::string>& dirs, const std::string& out_given, std::ostream& log) {
  if (dirs.empty())
    throw InputError("report: name at least one run directory (the --out of rotoropt optimize)");
  if (dirs.size() > 1 && out_given.empty())
    throw InputError("--out: needed with several runs (the directory for the overlaid report)");
  const std::string out = out_given.empty() ? (fs::path(dirs.front()) / "report").string() : out_given;
  // Everything is read and checked before anything is written.
  const nlohmann::ordered_json data = report::report_data(dirs);
  require_finite(data, "report data");
  const std::string python = report_python();
  if (::access(python.c_str(), X_OK) != 0)
    throw InputError(fmt::format(
        "report: the Python interpreter {} is missing (apt-get install python3-matplotlib, or set "
        "ROTOROPT_PYTHON)",
        python));
  if (run_program({python, "-c", "import matplotlib, numpy"}) != 0)
    throw InputError(fmt::format(
        "report: {} cannot import matplotlib and numpy (apt-get install python3-matplotlib)", python));

  std::error_code ec;
  fs::create_directories(out, ec);
  if (ec || !fs::is_directory(out))
    throw InputError(fmt::format("--out: cannot create the directory {} ({})", out, ec.message()));
  const std::string data_path = (fs::path(out) / "data.json").string();
  write_file_atomic(data_path, data.dump(1) + "\n");
  if (data.contains("study"))
    log << fmt::format("report of the {} study {} into {}\n", data["kind"].get<std::string>(), dirs.front(),
                       out);
  else
    log << fmt::format("report of {} {}{} into {}\n", dirs.size(), data.contains("sweeps") ? "sweep" : "run",
                       dirs.size() == 1 ? "" : "s", out);
  log.flush();
  const int status = run_program({python, "-c", std::string(report::kFiguresPy), data_path, out});
  if (status != 0)
    throw std::runtime_error(
        fmt::format("report: the figure script ({} -c report/figures.py) failed with "
                    "exit status {} on {}",
                    python, status, data_path));
  log << fmt::format("wrote {}\n", (fs::path(out) / "index.html").string());
  return 0;
}

}  // namespace rotoropt::commands
