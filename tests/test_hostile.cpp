// Hostile input (docs/input.md, "Plausibility"): every case in tests/hostile/, every shipped case with each
// of its values replaced by something hostile, and a few files made here (a folder, a FIFO, a 50 MB file) go
// through the command-line program with a wall-clock limit. Each must exit 0, 2 or 3 — never 1 (an
// internal error), never hang — print no NaN, and leave no result file behind on exit 2 or 3.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <ostream>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "rotoropt/input/case_input.hpp"
#include "rotoropt/input/plausibility.hpp"
#include "test_support.hpp"

namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

// Per case. The slowest admitted cases take 1.5-3 s alone in a Release build; two cores are shared by
// the suite and a loaded machine stretches that several times (10 s flaked at load 8), so the limit
// detects hangs, not slowness. Under AddressSanitizer (.ci/run) the 50-element case alone takes 30 s: there
// the limit only detects hangs, and the mutations use a subset of the values.
#if defined(ROTOROPT_SANITIZED)
constexpr auto kTimeout = 120s;
constexpr bool kSanitized = true;
#else
constexpr auto kTimeout = 30s;
constexpr bool kSanitized = false;
#endif

struct Outcome {
  bool timed_out = false;
  int status = -1;  // exit status, or -1 for a signal
  std::string out, err;
  double seconds = 0;
};

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// Runs the program with `args`, standard output and error to files in `dir`, killed after kTimeout.
Outcome run_cli(const std::vector<std::string>& args, const fs::path& dir) {
  const fs::path out = dir / "stdout", err = dir / "stderr";
  const auto start = std::chrono::steady_clock::now();
  const pid_t pid = ::fork();
  if (pid == 0) {
    const int o = ::open(out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int e = ::open(err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ::dup2(o, 1);
    ::dup2(e, 2);
    std::vector<char*> argv{const_cast<char*>(ROTOROPT_CLI)};
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    ::execv(ROTOROPT_CLI, argv.data());
    ::_exit(127);
  }
  Outcome r;
  int st = 0;
  while (true) {
    const pid_t w = ::waitpid(pid, &st, WNOHANG);
    if (w == pid) break;
    if (std::chrono::steady_clock::now() - start > kTimeout) {
      ::kill(pid, SIGKILL);
      ::waitpid(pid, &st, 0);
      r.timed_out = true;
      break;
    }
    std::this_thread::sleep_for(2ms);
  }
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  r.out = slurp(out);
  r.err = slurp(err);
  return r;
}

fs::path scratch(const std::string& name) {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  std::string test = std::string(info->test_suite_name()) + "_" + info->name();
  std::replace(test.begin(), test.end(), '/', '_');
  const fs::path dir =
      fs::temp_directory_path() / ("rotoropt_hostile_" + test + "_" + std::to_string(::getpid())) / name;
  fs::create_directories(dir);
  return dir;
}

// Whether `s` has the word nan or inf (any case), as printed for a non-finite double. (No std::regex:
// GCC 12 warns inside <regex> under -fsanitize=address.)
bool has_nan(const std::string& s) {
  const auto word_char = [](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; };
  std::string lower(s);
  std::transform(lower.begin(), lower.end(), lower.begin(),
                 [](char c) { return static_cast<char>(std::tolower(static_cast<unsigned char>(c))); });
  for (const std::string word : {"nan", "inf"}) {
    for (auto at = lower.find(word); at != std::string::npos; at = lower.find(word, at + 1)) {
      const bool starts = at == 0 || !word_char(lower[at - 1]);
      const bool ends = at + word.size() == lower.size() || !word_char(lower[at + word.size()]);
      if (starts && ends) return true;
    }
  }
  return false;
}

// The one line that says a case's ranges are widened (input::plausibility_notice): output the program
// may give on any outcome, so it is taken out before the checks below.
void remove_plausibility_notice(std::string& s) {
  rotoropt::input::CaseInput c;
  c.analysis.plausibility = rotoropt::input::Plausibility::idealized;
  const std::string line = *rotoropt::input::plausibility_notice(c) + "\n";
  if (const auto at = s.find(line); at != std::string::npos) s.erase(at, line.size());
}

// Runs `command` on `case_path` and checks everything asked of hostile input: an answer within the
// time limit, exit 0, 2 or 3, no non-finite number printed, no temporary file left, a JSON result
// only on exit 0, otherwise a one-line message. Returns a failure description, or "" when the run
// was well-behaved. Gives the run's outcome in `*outcome` if asked.
std::string check_case(const std::string& command, const std::string& case_path, const fs::path& dir,
                       Outcome* outcome = nullptr) {
  const fs::path json = dir / "result.json";
  fs::remove(json);
  Outcome r = run_cli({command, case_path, "--json", json.string()}, dir);
  if (outcome != nullptr) *outcome = r;
  remove_plausibility_notice(r.out);
  remove_plausibility_notice(r.err);
  const std::string what = command + " " + case_path;
  if (r.timed_out) return what + ": no answer within the time limit (killed)";
  if (r.status != 0 && r.status != 2 && r.status != 3)
    return what + ": exit " + std::to_string(r.status) + ": " + r.err;
  if (has_nan(r.out)) return what + ": printed a non-finite number: " + r.out.substr(0, 400);
  const bool wrote = fs::exists(json);
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().filename().string().rfind(".result.json.tmp", 0) == 0)
      return what + ": left a temporary file " + e.path().string();
  if (r.status == 0) {
    if (!wrote) return what + ": exit 0 without the result file";
    if (!nlohmann::json::accept(slurp(json))) return what + ": the result file is not JSON";
    if (!r.err.empty()) return what + ": exit 0 with a message: " + r.err;
    return "";
  }
  if (wrote) return what + ": exit " + std::to_string(r.status) + " but a result file was written";
  if (!r.out.empty()) return what + ": exit " + std::to_string(r.status) + " but printed results: " + r.out;
  if (std::count(r.err.begin(), r.err.end(), '\n') != 1 || r.err.back() != '\n')
    return what + ": the message is not one line: " + r.err;
  if (has_nan(r.err.substr(r.err.find(':') + 1)) && r.status == 3)
    return what + ": the convergence message has a non-finite number: " + r.err;
  return "";
}

std::vector<std::string> corpus_files() {
  std::vector<std::string> files;
  for (const auto& e : fs::directory_iterator(rotoropt::test::source_path("tests/hostile")))
    if (e.path().extension() == ".toml") files.push_back(e.path().filename().string());
  std::sort(files.begin(), files.end());
  return files;
}

class HostileCorpus : public ::testing::TestWithParam<std::string> {};

TEST_P(HostileCorpus, ExitsZeroTwoOrThreeInTime) {
  const std::string name = GetParam();
  // Under the sanitizer (memory errors, not timing) the largest case's Floquet stage (46 s there) is
  // left to the Release run; size_near_budget_response keeps a large mesh in the sanitized run.
  if (kSanitized && name == "size_near_budget_stability.toml") GTEST_SKIP() << "Release run only";
  const std::string path = rotoropt::test::source_path("tests/hostile/" + name);
  const fs::path dir = scratch("run");
  std::string failure = check_case("analyze", path, dir);
  if (failure.empty()) failure = check_case("modes", path, dir);
  EXPECT_EQ(failure, "");
  fs::remove_all(dir.parent_path());
}

INSTANTIATE_TEST_SUITE_P(Files, HostileCorpus, ::testing::ValuesIn(corpus_files()),
                         [](const ::testing::TestParamInfo<std::string>& info) {
                           std::string n = info.param.substr(0, info.param.size() - 5);
                           for (char& ch : n)
                             if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
                           return n;
                         });

// Every `key = value` line of a shipped case with its value replaced by each hostile value.
struct Mutation {
  std::string shipped;  // cases/*.toml
  std::string value;
  std::string label;
};

// For gtest's test names and messages (otherwise the bytes of the struct).
void PrintTo(const Mutation& m, std::ostream* os) {
  *os << m.shipped << " with " << m.value;
}

class HostileMutations : public ::testing::TestWithParam<Mutation> {};

TEST_P(HostileMutations, EveryKeyOfTheShippedCase) {
  const Mutation& m = GetParam();
  const std::string text = slurp(rotoropt::test::source_path(m.shipped));
  const fs::path dir = scratch("run");
  int cases = 0;
  // Each line "key = value" (a key at the start of the line): the value up to a comment or the end.
  for (std::size_t line = 0; line < text.size();) {
    const std::size_t end = std::min(text.find('\n', line), text.size());
    const std::size_t eq = text.find(" = ", line);
    const bool is_key =
        eq < end && std::all_of(text.begin() + static_cast<std::ptrdiff_t>(line),
                                text.begin() + static_cast<std::ptrdiff_t>(eq), [](char c) {
                                  return std::isalnum(static_cast<unsigned char>(c)) || c == '_';
                                });
    if (is_key && eq > line) {
      const std::string key = text.substr(line, eq - line);
      const std::size_t value_at = eq + 3;
      const std::size_t value_end = std::min(text.find('#', value_at), end);
      const std::string mutated = text.substr(0, value_at) + m.value + " " + text.substr(value_end);
      const fs::path file = dir / (key + ".toml");
      std::ofstream(file, std::ios::binary) << mutated;
      ++cases;
      EXPECT_EQ(check_case("analyze", file.string(), dir), "") << key << " = " << m.value;
    }
    line = end + 1;
  }
  EXPECT_GT(cases, 40) << "the shipped case has fewer keys than expected: is the pattern wrong?";
  fs::remove_all(dir.parent_path());
}

std::vector<Mutation> mutations() {
  const std::vector<std::pair<std::string, std::string>> values = {
      {"nan", "nan"},
      {"inf", "inf"},
      {"neg_inf", "-inf"},
      {"huge", "1e300"},
      {"neg_huge", "-1e300"},
      {"tiny", "1e-300"},
      {"zero", "0"},
      {"minus_one", "-1"},
      {"int_max", "2147483647"},
      {"int64_max", "9223372036854775807"},
      {"string", "\"x\""},
      {"empty_array", "[]"},
      {"nested_array", "[[1.0], [2.0]]"},
      {"boolean", "true"},
      {"inline_table", "{ a = 1 }"},
  };
  const std::set<std::string> sanitized_subset = {"nan", "huge", "zero", "string", "nested_array"};
  std::vector<Mutation> out;
  for (const char* shipped : {"cases/generic.toml", "cases/boxbeam.toml"})
    for (const auto& [label, v] : values)
      if (!kSanitized || sanitized_subset.count(label))
        out.push_back({shipped, v, std::string(fs::path(shipped).stem().string()) + "_" + label});
  return out;
}

INSTANTIATE_TEST_SUITE_P(Values, HostileMutations, ::testing::ValuesIn(mutations()),
                         [](const ::testing::TestParamInfo<Mutation>& info) { return info.param.label; });

// [analysis] plausibility = "idealized" (docs/input.md) widens the stiffness and hinge ranges to 1e3:
// each widened key at the new extreme, alone and all together, on the generic blade (an articulated
// root with a 0.05 hinge offset for the hinge keys), must still finish in seconds, with an analysis
// or a clean exit 3. The same values without the setting are refused (exit 2).
struct Widened {
  std::string label;
  std::vector<std::pair<std::string, std::string>> edits;  // "key = value" of cases/generic.toml -> new
};

void PrintTo(const Widened& w, std::ostream* os) {
  *os << w.label;
}

std::vector<Widened> widened() {
  const std::pair<std::string, std::string> articulated[] = {
      {"hub_offset = 0.0", "hub_offset = 0.05"}, {"root = \"hingeless\"", "root = \"articulated\""}};
  const std::pair<std::string, std::string> stiff[] = {
      {"EIy = 0.0108", "EIy = 1000"}, {"EIz = 0.0268", "EIz = 1000"}, {"GJ = 0.00615", "GJ = 1000"}};
  const std::string hinge[] = {"flap_spring", "lag_spring", "lag_damper"};
  std::vector<Widened> out;
  for (const auto& s : stiff) out.push_back({s.second.substr(0, s.second.find(' ')), {s}});
  out.push_back({"all_stiffnesses", {stiff[0], stiff[1], stiff[2]}});
  for (const auto& h : hinge)
    out.push_back({h,
                   {articulated[0],
                    articulated[1],
                    {"root = \"articulated\"", "root = \"articulated\"\n" + h + " = 1000"}}});
  Widened all{"everything", {articulated[0], articulated[1], stiff[0], stiff[1], stiff[2]}};
  std::string springs = "root = \"articulated\"";
  for (const auto& h : hinge) springs += "\n" + h + " = 1000";
  all.edits.push_back({"root = \"articulated\"", springs});
  out.push_back(all);
  // The stiff blade on an articulated root with no hinge springs (lag stiffness from the offset alone).
  out.push_back({"stiff_articulated", {articulated[0], articulated[1], stiff[0], stiff[1], stiff[2]}});
  return out;
}

class HostileIdealized : public ::testing::TestWithParam<Widened> {};

TEST_P(HostileIdealized, WidenedExtremesFinishInSeconds) {
  std::string text = slurp(rotoropt::test::source_path("cases/generic.toml"));
  for (const auto& [from, to] : GetParam().edits) {
    const auto at = text.find(from);
    ASSERT_NE(at, std::string::npos) << from;
    text.replace(at, from.size(), to);
  }
  const fs::path dir = scratch("run");
  const fs::path real = dir / "real.toml", ideal = dir / "idealized.toml";
  std::ofstream(real, std::ios::binary) << text;
  const std::string analysis = "[analysis]\n";
  ASSERT_NE(text.find(analysis), std::string::npos);
  text.replace(text.find(analysis), analysis.size(), analysis + "plausibility = \"idealized\"\n");
  std::ofstream(ideal, std::ios::binary) << text;
  // Refused with the default ranges ...
  const Outcome refused = run_cli({"analyze", real.string()}, dir);
  EXPECT_EQ(refused.status, 2) << refused.err;
  // ... admitted and finished with the widened ones: an analysis, or a clean exit 3.
  for (const char* command : {"analyze", "modes"}) {
    Outcome r;
    EXPECT_EQ(check_case(command, ideal.string(), dir, &r), "");
    EXPECT_TRUE(r.status == 0 || r.status == 3) << command << ": exit " << r.status << ": " << r.err;
    std::printf("%s: %s exit %d in %.2f s\n", GetParam().label.c_str(), command, r.status, r.seconds);
  }
  fs::remove_all(dir.parent_path());
}

INSTANTIATE_TEST_SUITE_P(Values, HostileIdealized, ::testing::ValuesIn(widened()),
                         [](const ::testing::TestParamInfo<Widened>& info) { return info.param.label; });

// The checks above rely on this detector: it must see what printf prints for non-finite doubles and
// nothing else.
TEST(HostileHelpers, NonFiniteDetector) {
  for (const char* yes : {"nan", "  -nan ", "Fx inf", "-inf\n", "NaN", "x=INF,"})
    EXPECT_TRUE(has_nan(yes)) << yes;
  for (const char* no :
       {"uniform inflow", "Drees inflow", "nano", "info", "0.0000", "", "rotoropt_hostile_x"})
    EXPECT_FALSE(has_nan(no)) << no;
}

// Paths that are not case files at all.
TEST(HostilePaths, FolderFifoDeviceMissingAndEmpty) {
  const fs::path dir = scratch("paths");
  const fs::path fifo = dir / "fifo.toml";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  const fs::path empty = dir / "empty.toml";
  std::ofstream(empty).close();
  for (const std::string& p : {dir.string(), fifo.string(), std::string("/dev/zero"),
                               (dir / "missing.toml").string(), empty.string()}) {
    const fs::path run = scratch("run");
    const std::string failure = check_case("analyze", p, run);
    EXPECT_EQ(failure, "") << p;
    // None of these is a case: all are bad input.
    const Outcome r = run_cli({"modes", p}, run);
    EXPECT_EQ(r.status, 2) << p << ": " << r.err;
  }
  fs::remove_all(dir.parent_path());
}

// A 50 MB file: a valid case followed by 50 MB of comment lines, and 50 MB of garbage.
TEST(HostilePaths, FiftyMegabyteFiles) {
  const fs::path dir = scratch("big");
  const std::string shipped = slurp(rotoropt::test::source_path("cases/generic.toml"));
  const std::string line = "# " + std::string(98, 'x') + "\n";
  {
    std::ofstream big(dir / "comments.toml", std::ios::binary);
    big << shipped;
    for (int i = 0; i < 530000; ++i) big << line;
  }
  {
    std::ofstream big(dir / "garbage.toml", std::ios::binary);
    std::string chunk(1 << 20, '\0');
    unsigned x = 12345;
    for (char& ch : chunk) ch = static_cast<char>((x = x * 1103515245u + 12345u) >> 24);
    for (int i = 0; i < 50; ++i) big << chunk;
  }
  ASSERT_GE(fs::file_size(dir / "comments.toml"), 50u << 20);
  const fs::path run = scratch("run");
  const Outcome ok = run_cli({"modes", (dir / "comments.toml").string()}, run);
  EXPECT_FALSE(ok.timed_out);
  EXPECT_EQ(ok.status, 0) << ok.err;  // comments are still a valid case
  EXPECT_EQ(check_case("analyze", (dir / "garbage.toml").string(), run), "");
  fs::remove_all(dir.parent_path());
}

}  // namespace
