// The reported optimum of `rotoropt optimize` (docs/optimization.md): the best point within the
// feasibility tolerance, restored when the optimizer ends a hair outside; which iteration was kept and
// why; one definition of the counts across the log, history.json and the recorder; a refused run that
// leaves --out as it found it; a --resume of a finished run that changes nothing.
#include <gtest/gtest.h>
#include <sqlite3.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <regex>
#include <string>

#include "cli_runner.hpp"
#include "test_support.hpp"

namespace {

namespace fs = std::filesystem;

struct CliRun {
  int status;
  std::string out;
};

fs::path scratch_root() {
  const fs::path dir = fs::temp_directory_path() / ("rotoropt_optimum_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  return dir;
}

CliRun run(const std::string& args) {
  const rotoropt::test::CliProcess p = rotoropt::test::run_cli(args, scratch_root() / "stderr");
  return {p.status, p.out};
}

std::string read_text(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

std::string stderr_text() {
  return read_text(scratch_root() / "stderr");
}

// A shipped case with one piece of text replaced, in scratch under `name`.
std::string case_copy(const std::string& shipped, const std::string& name, const std::string& from = "",
                      const std::string& to = "") {
  std::string text = read_text(rotoropt::test::source_path(shipped));
  if (!from.empty()) {
    const auto at = text.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    if (at != std::string::npos) text.replace(at, from.size(), to);
  }
  const fs::path path = scratch_root() / name;
  std::ofstream(path) << text;
  return path.string();
}

// The soft-inplane case, run once for the suite (about 30 s; fewer iterations under the sanitizer).
class SoftInplaneOptimum : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
#if defined(ROTOROPT_SANITIZED)
    const std::string path = case_copy("tests/cases/softinplane-opt.toml", "softinplane.toml",
                                       "max_iterations = 40", "max_iterations = 5");
#else
    const std::string path = case_copy("tests/cases/softinplane-opt.toml", "softinplane.toml");
#endif
    out_ = new fs::path(scratch_root() / "softinplane");
    fs::remove_all(*out_);
    run_ = new CliRun(run("optimize " + path + " --out " + out_->string()));
    case_path_ = new std::string(path);
  }
  static void TearDownTestSuite() {
    delete out_, delete run_, delete case_path_;
  }
  static nlohmann::json history() {
    return nlohmann::json::parse(read_text(*out_ / "history.json"));
  }
  static fs::path* out_;
  static CliRun* run_;
  static std::string* case_path_;
};
fs::path* SoftInplaneOptimum::out_ = nullptr;
CliRun* SoftInplaneOptimum::run_ = nullptr;
std::string* SoftInplaneOptimum::case_path_ = nullptr;

// The kept iteration is the one the log names, and the lowest J among history's iterations within the
// tolerance, computed here from each iteration's functions and the constraints' bounds.
TEST_F(SoftInplaneOptimum, ReportsTheBestIterationWithinTheTolerance) {
  ASSERT_TRUE(run_->status == 0 || run_->status == 4) << stderr_text() << run_->out;
  const auto h = history();
  const double tol = h["termination"]["feasibility_tolerance"];
  EXPECT_EQ(tol, 1e-5);
  const int kept = h["kept"]["iteration"];
  std::smatch m;
  ASSERT_TRUE(std::regex_search(run_->out, m, std::regex("kept iteration (\\d+)"))) << run_->out;
  EXPECT_EQ(std::stoi(m[1]), kept);
  int best = -1;
  double best_j = 1e300, worst_at_kept = 0.0;
  for (const auto& it : h["iterations"]) {
    double worst = -1e300;
    for (const auto& c : h["constraints"]) {
      const double f = it["functions"][c["function"].get<std::string>()];
      const double b = c["bound"], s = c["scale"];
      worst = std::max(worst, (c["upper"].get<bool>() ? f - b : b - f) / s);
    }
    EXPECT_EQ(it["feasible"].get<bool>(), worst <= tol + 1e-12) << it["iteration"];
    if (worst <= tol && it["objective"].get<double>() < best_j)
      best_j = it["objective"], best = it["iteration"], worst_at_kept = worst;
  }
  EXPECT_EQ(best, kept);
  EXPECT_TRUE(h["kept"]["feasible"].get<bool>());
  EXPECT_NEAR(h["kept"]["max_violation"].get<double>(), worst_at_kept, 1e-9);
  // history's optimum is the kept point's own re-analysis.
  EXPECT_NEAR(h["optimum"]["objective"].get<double>(), best_j, 1e-9 * best_j);
#if !defined(ROTOROPT_SANITIZED)
  // The optimizer's last iterate is a hair outside (1.7e-5 scaled); the restoration brings it inside.
  EXPECT_EQ(h["kept"]["phase"], "restoration") << h["kept"];
  EXPECT_EQ(kept, h["iterations"].back()["iteration"].get<int>());
#endif
}

// optimum.toml re-analysed by `modes` and `analyze` meets every constraint within the tolerance.
TEST_F(SoftInplaneOptimum, OptimumReanalysedMeetsEveryConstraint) {
  ASSERT_TRUE(run_->status == 0 || run_->status == 4) << stderr_text();
  const auto h = history();
  const double tol = h["termination"]["feasibility_tolerance"];
  const std::string optimum = (*out_ / "optimum.toml").string();
  const CliRun mo = run("modes " + optimum + " --count 40 --json -");
  ASSERT_EQ(mo.status, 0) << stderr_text();
  const CliRun an = run("analyze " + optimum + " --json -");
  ASSERT_EQ(an.status, 0) << stderr_text();
  const auto jm = nlohmann::json::parse(mo.out), ja = nlohmann::json::parse(an.out);
  std::map<std::string, double> v{{"autorotation", jm["autorotation_inertia_ratio"]}};
  for (const auto& f : jm["frequencies"]) v["omega_" + f["label"].get<std::string>()] = f["per_rev"];
  for (const auto& r : ja["stability"]) v["alpha_" + r["label"].get<std::string>()] = r["real"];
  for (const auto& c : h["constraints"]) {
    const std::string f = c["function"];
    ASSERT_TRUE(v.count(f)) << f;
    const double b = c["bound"], s = c["scale"];
    EXPECT_LE((c["upper"].get<bool>() ? v[f] - b : b - v[f]) / s, tol) << c["name"];
  }
  EXPECT_NEAR(ja["objective"].get<double>(), h["optimum"]["objective"].get<double>(),
              1e-9 * h["optimum"]["objective"].get<double>());
}

// Analyses, sensitivities and failed points: the log's last line and its analyses column,
// history.json and the recorder (SQLite read here) agree.
TEST_F(SoftInplaneOptimum, CountsAgreeBetweenLogHistoryAndRecorder) {
  ASSERT_TRUE(run_->status == 0 || run_->status == 4) << stderr_text();
  const auto h = history();
  const auto& counts = h["counts"];
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open_v2((*out_ / "recorder.sqlite").c_str(), &db, SQLITE_OPEN_READONLY, nullptr),
            SQLITE_OK);
  int records = 0, analyses = 0, sensitivities = 0, failed = 0, last_iteration_analyses = -1, iterations = 0;
  sqlite3_stmt* st = nullptr;
  ASSERT_EQ(sqlite3_prepare_v2(db, "SELECT ok, timing_stages FROM analyses ORDER BY id", -1, &st, nullptr),
            SQLITE_OK);
  while (sqlite3_step(st) == SQLITE_ROW) {
    ++records;
    failed += sqlite3_column_int(st, 0) == 0;
    const auto stages = nlohmann::json::parse(reinterpret_cast<const char*>(sqlite3_column_text(st, 1)));
    for (const auto& s : stages) analyses += s == "analysis", sensitivities += s == "sensitivity";
  }
  sqlite3_finalize(st);
  ASSERT_EQ(sqlite3_prepare_v2(db, "SELECT analyses FROM iterations ORDER BY seq", -1, &st, nullptr),
            SQLITE_OK);
  while (sqlite3_step(st) == SQLITE_ROW) ++iterations, last_iteration_analyses = sqlite3_column_int(st, 0);
  sqlite3_finalize(st);
  sqlite3_close(db);
  EXPECT_EQ(counts["records"].get<int>(), records);
  EXPECT_EQ(counts["analyses"].get<int>(), analyses);
  EXPECT_EQ(counts["sensitivities"].get<int>(), sensitivities);
  EXPECT_EQ(counts["failed_points"].get<int>(), failed);
  EXPECT_EQ(static_cast<int>(h["iterations"].size()), iterations);
  EXPECT_EQ(last_iteration_analyses, analyses);  // the restoration's last line comes after every record
  std::smatch m;
  ASSERT_TRUE(std::regex_search(
      run_->out, m, std::regex("(\\d+) iterations, (\\d+) analyses, (\\d+) sensitivities, (\\d+) failed")))
      << run_->out;
  EXPECT_EQ(std::stoi(m[1]), counts["iterations"].get<int>());
  EXPECT_EQ(std::stoi(m[2]), analyses);
  EXPECT_EQ(std::stoi(m[3]), sensitivities);
  EXPECT_EQ(std::stoi(m[4]), failed);
  // The analyses column of the last iteration line (the sixth field).
  std::string last_line;
  std::istringstream lines(run_->out);
  for (std::string l; std::getline(lines, l);)
    if (std::regex_search(l, std::regex("^\\s*\\d+ \\d\\.\\d+e[-+]\\d+ "))) last_line = l;
  std::istringstream fields(last_line);
  std::string f[6];
  for (auto& x : f) fields >> x;
  EXPECT_EQ(f[5], std::to_string(analyses)) << last_line;
}

// --resume of the finished run: one line, exit 0, history.json and the recorder byte for byte as they were.
TEST_F(SoftInplaneOptimum, ResumeOfAFinishedRunChangesNothing) {
  ASSERT_TRUE(run_->status == 0 || run_->status == 4) << stderr_text();
  std::map<std::string, std::string> before;
  for (const auto& e : fs::directory_iterator(*out_)) before[e.path().filename()] = read_text(e.path());
  const CliRun r = run("optimize " + *case_path_ + " --out " + out_->string() + " --resume");
  EXPECT_EQ(r.status, 0) << stderr_text();
  EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << r.out;
  EXPECT_NE(r.out.find("--resume changes nothing"), std::string::npos) << r.out;
  std::map<std::string, std::string> after;
  for (const auto& e : fs::directory_iterator(*out_)) after[e.path().filename()] = read_text(e.path());
  EXPECT_EQ(before, after);
}

// A refused optimize leaves --out as it found it (absent stays absent, an empty folder stays empty),
// and the corrected case then runs without --resume.
TEST(OptimizeFiles, RefusedRunLeavesItsOutputFolderUnchanged) {
  const std::string bad =
      case_copy("cases/boxbeam-case2.toml", "bad.toml", "1T = [2.50, 6.50]", "5T = [2.50, 6.50]");
  const fs::path absent = scratch_root() / "absent", empty = scratch_root() / "empty";
  fs::remove_all(absent);
  fs::remove_all(empty);
  fs::create_directories(empty);
  for (const fs::path& out : {absent, empty}) {
    const CliRun r = run("optimize " + bad + " --out " + out.string());
    EXPECT_EQ(r.status, 2);
    const std::string err = stderr_text();
    EXPECT_NE(err.find("the response basis has no mode 5T"), std::string::npos) << err;
    EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
  }
  EXPECT_FALSE(fs::exists(absent));
  EXPECT_TRUE(fs::is_directory(empty));
  EXPECT_TRUE(fs::is_empty(empty));
  // A bad feasibility_tolerance: one line naming the key.
  const std::string tol = case_copy("cases/boxbeam-case2.toml", "tol.toml", "max_iterations = 40",
                                    "max_iterations = 40\nfeasibility_tolerance = 0.5");
  EXPECT_EQ(run("optimize " + tol + " --out " + absent.string()).status, 2);
  EXPECT_NE(stderr_text().find("optimization.feasibility_tolerance"), std::string::npos) << stderr_text();
  EXPECT_FALSE(fs::exists(absent));
  // The corrected case, without --resume: the iteration limit, not "exists; pass --resume".
  const std::string good =
      case_copy("cases/boxbeam-case2.toml", "good.toml", "max_iterations = 40", "max_iterations = 1");
  for (const fs::path& out : {absent, empty}) {
    const CliRun r = run("optimize " + good + " --out " + out.string());
    EXPECT_EQ(r.status, 4) << stderr_text();
    EXPECT_TRUE(fs::exists(out / "history.json"));
  }
}

}  // namespace
