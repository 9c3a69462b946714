// The case recorder (src/rotoropt/recorder): bit-exact round trips, survival of SIGKILL, and the
// rejection, without a byte changed, of databases that are not this case's intact recorder database.
#include <gtest/gtest.h>
#include <signal.h>
#include <sqlite3.h>
#include <sys/wait.h>
#include <unistd.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>
#include <type_traits>

#include "rotoropt/core/errors.hpp"
#include "rotoropt/recorder/recorder.hpp"

namespace fs = std::filesystem;
using rotoropt::InputError;
using rotoropt::recorder::AnalysisRecord;
using rotoropt::recorder::CaseRecorder;
using rotoropt::recorder::IterationRecord;
using rotoropt::recorder::read_recorder;
using rotoropt::recorder::RecordedRun;

namespace {

const std::string kKey = "sha256:0123456789abcdef";
const std::string kMeta = R"({"case":"cases/demo.toml","optimizer":"slsqp","variables":["x0","x1"]})";

// A fresh directory per test.
class Recorder : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ =
        fs::temp_directory_path() / ("rotoropt_recorder_" + std::to_string(::getpid()) + "_" + info->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string file(const std::string& name) const { return (dir_ / name).string(); }
  fs::path dir_;
};

std::string read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}
void write_bytes(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), std::streamsize(bytes.size()));
}

std::uint64_t bits(double d) {
  return std::bit_cast<std::uint64_t>(d);
}

// Same sizes and the same bits in every element.
::testing::AssertionResult bit_equal(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  if (a.rows() != b.rows() || a.cols() != b.cols())
    return ::testing::AssertionFailure()
           << "sizes " << a.rows() << "x" << a.cols() << " vs " << b.rows() << "x" << b.cols();
  for (Eigen::Index j = 0; j < a.cols(); ++j)
    for (Eigen::Index i = 0; i < a.rows(); ++i)
      if (bits(a(i, j)) != bits(b(i, j)))
        return ::testing::AssertionFailure()
               << "element (" << i << "," << j << "): " << a(i, j) << " vs " << b(i, j);
  return ::testing::AssertionSuccess();
}

// Values whose decimal or REAL-column round trips are not exact.
std::vector<double> tricky() {
  const double dmin = std::numeric_limits<double>::denorm_min();
  return {0.1,
          1.0 / 3.0,
          -0.0,
          0.0,
          1e-300,
          dmin,
          12345 * dmin,  // a denormal
          -std::numeric_limits<double>::min() / 3,
          std::numeric_limits<double>::max(),
          std::numeric_limits<double>::lowest(),
          std::nextafter(1.0, 2.0),
          std::numeric_limits<double>::infinity(),
          -std::numeric_limits<double>::infinity(),
          2.0,
          -7.0,
          6.02214076e23};
}

// Analysis i, deterministic: x of nx variables, three functions, a gradient when `gradient`.
AnalysisRecord make_analysis(int i, Eigen::Index nx = 7, bool gradient = true) {
  const auto t = tricky();
  AnalysisRecord r;
  r.x.resize(nx);
  for (Eigen::Index k = 0; k < nx; ++k) r.x(k) = t[size_t(k + i) % t.size()] * (k % 2 ? 1.0 : -1.0);
  r.functions = {"power", "hub_vertical_4p", "damping_lag_1"};
  r.values.resize(3);
  for (int k = 0; k < 3; ++k) r.values(k) = t[size_t(3 * i + k + 1) % t.size()] / (i + 3.0);
  if (gradient) {
    r.gradient.resize(3, nx);
    for (Eigen::Index c = 0; c < nx; ++c)
      for (int k = 0; k < 3; ++k) r.gradient(k, c) = t[size_t(k * 5 + c + i) % t.size()] * (1.0 + 0.1 * c);
  }
  r.timing_s = {{"trim", 0.1 * (i + 1)}, {"response", 1.0 / 3.0}, {"gradient", -0.0}};
  return r;
}

void expect_same(const AnalysisRecord& a, const AnalysisRecord& b) {
  EXPECT_EQ(a.id, b.id);
  EXPECT_EQ(a.ok, b.ok);
  EXPECT_EQ(a.failure, b.failure);
  EXPECT_EQ(a.functions, b.functions);
  EXPECT_TRUE(bit_equal(a.x, b.x));
  EXPECT_TRUE(bit_equal(a.values, b.values));
  EXPECT_TRUE(bit_equal(a.gradient, b.gradient));
  ASSERT_EQ(a.timing_s.size(), b.timing_s.size());
  for (size_t i = 0; i < a.timing_s.size(); ++i) {
    EXPECT_EQ(a.timing_s[i].first, b.timing_s[i].first);
    EXPECT_EQ(bits(a.timing_s[i].second), bits(b.timing_s[i].second));
  }
}

void expect_same(const IterationRecord& a, const IterationRecord& b) {
  EXPECT_EQ(a.iteration, b.iteration);
  EXPECT_EQ(bits(a.objective), bits(b.objective));
  EXPECT_EQ(bits(a.max_constraint), bits(b.max_constraint));
  EXPECT_EQ(bits(a.step), bits(b.step));
  EXPECT_EQ(bits(a.elapsed_s), bits(b.elapsed_s));
  EXPECT_EQ(a.active, b.active);
  EXPECT_EQ(a.analyses, b.analyses);
  EXPECT_EQ(a.feasible, b.feasible);
  EXPECT_TRUE(bit_equal(a.x, b.x));
}

// A valid recorder database at `path` with `n` analyses (gradient of 3 × nx each) and two iterations.
void make_database(const std::string& path, int n, Eigen::Index nx = 7) {
  CaseRecorder rec(path, kKey, kMeta, false);
  for (int i = 0; i < n; ++i) {
    auto a = make_analysis(i, nx);
    rec.record_analysis(a);
  }
  IterationRecord it;
  it.iteration = 1;
  it.x = make_analysis(0, nx).x;
  rec.record_iteration(it);
  it.iteration = 2;
  rec.record_iteration(it);
}

// The error's message names the file, is one line and contains `what`.
template <class F>
void expect_input_error(F&& f, const std::string& path, const std::string& what) {
  try {
    f();
    ADD_FAILURE() << "no InputError for " << path;
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find(path), std::string::npos) << m;
    EXPECT_NE(m.find(what), std::string::npos) << m;
    EXPECT_EQ(m.find('\n'), std::string::npos) << m;
  }
}

void make_sqlite(const std::string& path, const std::string& sql) {
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
  char* err = nullptr;
  const int rc = sqlite3_exec(db, sql.c_str(), nullptr, nullptr, &err);
  const std::string m = err ? err : "";
  sqlite3_free(err);
  sqlite3_close(db);
  ASSERT_EQ(rc, SQLITE_OK) << m;
}

}  // namespace

// 1. Every double bit for bit, the sizes, strings, order and ids, in the recorder that wrote them and
// after reopening.
TEST_F(Recorder, RoundTripIsBitExact) {
  const std::string path = file("rt.db");
  std::vector<AnalysisRecord> written;
  std::vector<IterationRecord> iterations;
  {
    CaseRecorder rec(path, kKey, kMeta, false);
    EXPECT_EQ(rec.path(), path);
    for (int i = 0; i < 6; ++i) {
      auto a = make_analysis(i, 7 + i, i != 2);  // analysis 2 without a gradient (0×0)
      if (i == 4) {                              // a failed analysis: no values
        a.ok = false;
        a.failure = "no trim: collective residual 3.2e-2 after 40 iterations — \"quoted\", ünïcode";
        a.values.resize(0);
        a.gradient.resize(0, 0);
      }
      if (i == 5) {  // nothing but a design vector
        a.functions.clear();
        a.values.resize(0);
        a.gradient.resize(0, 0);
        a.timing_s.clear();
      }
      rec.record_analysis(a);
      EXPECT_EQ(a.id, i);
      written.push_back(a);
    }
    const auto t = tricky();
    for (int k = 0; k < 4; ++k) {
      IterationRecord it;
      it.iteration = k;
      it.objective = t[size_t(k)];
      it.max_constraint = t[size_t(k + 4)];
      it.step = t[size_t(k + 8)];
      it.elapsed_s = 0.1 * k;
      it.active = k == 0 ? std::vector<int>{} : std::vector<int>{0, k, 17};
      it.analyses = 3 * k + 1;
      it.feasible = k % 2 == 1;
      it.x = written[size_t(k)].x;
      rec.record_iteration(it);
      iterations.push_back(it);
    }
    const auto a = rec.analyses();
    ASSERT_EQ(a.size(), written.size());
    for (size_t i = 0; i < a.size(); ++i) expect_same(a[i], written[i]);
    EXPECT_EQ(rec.metadata(), kMeta);
  }
  EXPECT_FALSE(fs::exists(path + "-wal"));  // a clean close checkpoints the log into the database
  CaseRecorder rec(path, kKey, "{}", true);
  EXPECT_EQ(rec.metadata(), kMeta);  // stored once, at creation
  const auto a = rec.analyses();
  ASSERT_EQ(a.size(), written.size());
  for (size_t i = 0; i < a.size(); ++i) expect_same(a[i], written[i]);
  EXPECT_EQ(a[2].gradient.rows(), 0);
  EXPECT_EQ(a[2].gradient.cols(), 0);
  const auto it = rec.iterations();
  ASSERT_EQ(it.size(), iterations.size());
  for (size_t i = 0; i < it.size(); ++i) expect_same(it[i], iterations[i]);
  // Ids continue after a resume.
  auto next = make_analysis(6);
  rec.record_analysis(next);
  EXPECT_EQ(next.id, 6);
  ASSERT_EQ(rec.analyses().size(), 7u);
  expect_same(rec.analyses().back(), next);
}

// 2. A child records N analyses and dies by SIGKILL inside the transaction of the next one (after its
// rows are written, before COMMIT; a large record, so that SQLite has already spilled uncommitted
// pages into the log). Resuming yields exactly the N completed analyses, bit for bit.
TEST_F(Recorder, SigkillInsideARecordLeavesTheCompletedOnes) {
  const std::string path = file("killed.db");
  constexpr int N = 5;
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    try {
      CaseRecorder rec(path, kKey, kMeta, false);
      for (int i = 0; i < N; ++i) {
        auto a = make_analysis(i);
        rec.record_analysis(a);
      }
      rec.set_before_commit_hook([] { raise(SIGKILL); });
      auto big = make_analysis(N, 200000);  // 6.4 MB of doubles, more than SQLite's page cache
      rec.record_analysis(big);
    } catch (...) {
      _exit(3);
    }
    _exit(4);  // not reached: the hook kills the process
  }
  int status = 0;
  ASSERT_EQ(waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFSIGNALED(status)) << "child exit status " << WEXITSTATUS(status);
  ASSERT_EQ(WTERMSIG(status), SIGKILL);
  EXPECT_TRUE(fs::exists(path + "-wal"));  // the committed records are in the log, not yet checkpointed
  EXPECT_GT(fs::file_size(path + "-wal"), 4u << 20);  // and so are the uncommitted pages of the last one

  // Reading for a report: the completed records, and the database and its log left as they were.
  const std::string db_before = read_bytes(path), wal_before = read_bytes(path + "-wal");
  const RecordedRun run = read_recorder(path);
  EXPECT_EQ(run.case_key, kKey);
  EXPECT_EQ(run.metadata, kMeta);
  ASSERT_EQ(run.analyses.size(), size_t(N));
  for (int i = 0; i < N; ++i) {
    auto expected = make_analysis(i);
    expected.id = i;
    expect_same(run.analyses[size_t(i)], expected);
  }
  EXPECT_TRUE(run.iterations.empty());
  EXPECT_EQ(read_bytes(path), db_before);
  EXPECT_EQ(read_bytes(path + "-wal"), wal_before);

  CaseRecorder rec(path, kKey, kMeta, true);
  const auto a = rec.analyses();
  ASSERT_EQ(a.size(), size_t(N));
  for (int i = 0; i < N; ++i) {
    auto expected = make_analysis(i);
    expected.id = i;
    expect_same(a[size_t(i)], expected);
  }
  auto next = make_analysis(N);
  rec.record_analysis(next);
  EXPECT_EQ(next.id, N);
}

// 2b. The parent kills the child at an arbitrary moment while it records as fast as it can: every
// analysis the child reported done is there, intact, and nothing else but complete analyses.
TEST_F(Recorder, SigkillFromTheParentAtAnArbitraryMoment) {
  const std::string path = file("killed2.db");
  int fds[2];
  ASSERT_EQ(pipe(fds), 0);
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    close(fds[0]);
    try {
      CaseRecorder rec(path, kKey, kMeta, false);
      for (int i = 0;; ++i) {
        auto a = make_analysis(i, 2000);
        rec.record_analysis(a);
        const char c = 'x';
        if (write(fds[1], &c, 1) != 1) _exit(5);
      }
    } catch (...) {
      _exit(3);
    }
  }
  close(fds[1]);
  constexpr int kReported = 8;
  for (int i = 0; i < kReported; ++i) {
    char c = 0;
    ASSERT_EQ(read(fds[0], &c, 1), 1);
  }
  ASSERT_EQ(kill(pid, SIGKILL), 0);
  int status = 0;
  ASSERT_EQ(waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFSIGNALED(status));
  int reported = kReported;
  char c = 0;
  while (read(fds[0], &c, 1) == 1) ++reported;
  close(fds[0]);

  CaseRecorder rec(path, kKey, kMeta, true);
  const auto a = rec.analyses();
  ASSERT_GE(a.size(), size_t(reported));      // every reported analysis survived
  ASSERT_LE(a.size(), size_t(reported) + 1);  // at most one more: committed, but not yet reported
  for (size_t i = 0; i < a.size(); ++i) {
    auto expected = make_analysis(int(i), 2000);
    expected.id = int(i);
    expect_same(a[i], expected);
  }
}

// 3. Another case's key: InputError naming the mismatch, not a byte of the database changed (also
// when the database holds an uncheckpointed log, as after a crash).
TEST_F(Recorder, OtherCaseKeyIsRejectedAndTheFileIsUnchanged) {
  const std::string path = file("case.db");
  make_database(path, 4);
  const std::string before = read_bytes(path);
  expect_input_error([&] { CaseRecorder(path, "sha256:another", kMeta, true); }, path, "case key mismatch");
  EXPECT_EQ(read_bytes(path), before);
  EXPECT_FALSE(fs::exists(path + "-wal"));
  EXPECT_FALSE(fs::exists(path + "-shm"));
  EXPECT_NO_THROW(CaseRecorder(path, kKey, kMeta, true));

  // A crashed run: records still in the -wal file.
  const std::string crashed = file("crashed.db");
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    try {
      CaseRecorder rec(crashed, kKey, kMeta, false);
      for (int i = 0; i < 3; ++i) {
        auto a = make_analysis(i);
        rec.record_analysis(a);
      }
      raise(SIGKILL);  // with the recorder open: no close, no checkpoint
    } catch (...) {
      _exit(3);
    }
    _exit(4);
  }
  int status = 0;
  ASSERT_EQ(waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFSIGNALED(status));
  ASSERT_TRUE(fs::exists(crashed + "-wal"));
  const std::string db_before = read_bytes(crashed), wal_before = read_bytes(crashed + "-wal");
  expect_input_error([&] { CaseRecorder(crashed, "sha256:another", kMeta, true); }, crashed,
                     "case key mismatch");
  EXPECT_EQ(read_bytes(crashed), db_before);
  EXPECT_EQ(read_bytes(crashed + "-wal"), wal_before);
  CaseRecorder rec(crashed, kKey, kMeta, true);
  EXPECT_EQ(rec.analyses().size(), 3u);
}

// 4. Random bytes and a text file: InputError, file unchanged.
TEST_F(Recorder, CorruptFileIsRejectedAndUnchanged) {
  std::mt19937 rng(12345);
  std::string random(64 * 1024, '\0');
  for (char& ch : random) ch = static_cast<char>(rng() & 0xFF);
  const std::string noise = file("noise.db"), text = file("text.db");
  write_bytes(noise, random);
  write_bytes(text, "[optimizer]\nalgorithm = \"slsqp\"\n");
  for (const auto& path : {noise, text}) {
    const std::string before = read_bytes(path);
    expect_input_error([&] { CaseRecorder(path, kKey, kMeta, true); }, path,
                       "not a readable SQLite database");
    EXPECT_EQ(read_bytes(path), before);
    EXPECT_FALSE(fs::exists(path + "-wal"));
  }
}

// 4b. A valid database truncated to half its size: InputError, file unchanged.
TEST_F(Recorder, TruncatedDatabaseIsRejectedAndUnchanged) {
  const std::string valid = file("valid.db"), cut = file("cut.db");
  make_database(valid, 200, 40);  // about 200 kB
  fs::copy_file(valid, cut);
  const auto size = fs::file_size(cut);
  ASSERT_GT(size, 100000u);
  fs::resize_file(cut, size / 2);
  const std::string before = read_bytes(cut);
  expect_input_error([&] { CaseRecorder(cut, kKey, kMeta, true); }, cut, "corrupt or truncated");
  EXPECT_EQ(read_bytes(cut), before);
  EXPECT_EQ(CaseRecorder(valid, kKey, kMeta, true).analyses().size(), 200u);  // the original is fine

  // A damaged b-tree page in the middle of the file (not page 1): the integrity check finds it.
  const std::string damaged = file("damaged.db");
  fs::copy_file(valid, damaged);
  std::string bytes = read_bytes(damaged);
  const size_t page = bytes.size() / 2 / 4096 * 4096;
  for (size_t i = page; i < page + 64; ++i) bytes[i] = static_cast<char>(0xA5);
  write_bytes(damaged, bytes);
  expect_input_error([&] { CaseRecorder(damaged, kKey, kMeta, true); }, damaged, "recorder database");
  EXPECT_EQ(read_bytes(damaged), bytes);
}

// 5. resume == false on an existing file; resume == true without a file.
TEST_F(Recorder, ExistingFileWithoutResumeAndMissingFileWithResume) {
  const std::string path = file("exists.db");
  make_database(path, 2);
  const std::string before = read_bytes(path);
  expect_input_error([&] { CaseRecorder(path, kKey, kMeta, false); }, path,
                     "exists; pass --resume to continue it or choose another --out");
  EXPECT_EQ(read_bytes(path), before);
  const std::string other = file("some.txt");  // any file, not only a database
  write_bytes(other, "hello");
  expect_input_error([&] { CaseRecorder(other, kKey, kMeta, false); }, other, "exists");
  EXPECT_EQ(read_bytes(other), "hello");

  const std::string missing = file("missing.db");
  expect_input_error([&] { CaseRecorder(missing, kKey, kMeta, true); }, missing, "does not exist");
  EXPECT_FALSE(fs::exists(missing));
}

// 6. Valid SQLite databases that are not rotoropt recorder databases, or of another schema version.
TEST_F(Recorder, ForeignSqliteDatabaseIsRejected) {
  const std::string foreign = file("foreign.db");
  make_sqlite(foreign,
              "CREATE TABLE cases (id INTEGER PRIMARY KEY, name TEXT); INSERT INTO cases VALUES (1,'a');");
  std::string before = read_bytes(foreign);
  expect_input_error([&] { CaseRecorder(foreign, kKey, kMeta, true); }, foreign,
                     "not a rotoropt recorder database");
  EXPECT_EQ(read_bytes(foreign), before);
  expect_input_error([&] { read_recorder(foreign); }, foreign, "not a rotoropt recorder database");
  EXPECT_EQ(read_bytes(foreign), before);
  EXPECT_FALSE(fs::exists(foreign + "-wal") || fs::exists(foreign + "-shm"));
  expect_input_error([&] { read_recorder(file("absent.db")); }, file("absent.db"), "does not exist");

  // Our application_id but a meta table of another format.
  const std::string impostor = file("impostor.db");
  make_sqlite(
      impostor,
      "PRAGMA application_id=1380930639;"
      "CREATE TABLE meta (format TEXT, schema_version INTEGER, case_key TEXT, metadata TEXT, created TEXT);"
      "INSERT INTO meta VALUES ('openmdao', 1, '" +
          kKey + "', '{}', 'now');");
  before = read_bytes(impostor);
  expect_input_error([&] { CaseRecorder(impostor, kKey, kMeta, true); }, impostor,
                     "not a rotoropt recorder database");
  EXPECT_EQ(read_bytes(impostor), before);

  // A recorder database of a later schema version.
  const std::string later = file("later.db");
  make_database(later, 1);
  make_sqlite(later, "UPDATE meta SET schema_version = 99;");
  before = read_bytes(later);
  expect_input_error([&] { CaseRecorder(later, kKey, kMeta, true); }, later, "schema version 99");
  EXPECT_EQ(read_bytes(later), before);

  // A recorder database whose analyses table lost a column.
  const std::string altered = file("altered.db");
  make_database(altered, 1);
  make_sqlite(altered, "ALTER TABLE analyses DROP COLUMN timing_s;");
  before = read_bytes(altered);
  expect_input_error([&] { CaseRecorder(altered, kKey, kMeta, true); }, altered, "analyses");
  EXPECT_EQ(read_bytes(altered), before);

  // A recorded size that does not match its BLOB (the resume reads every record back).
  const std::string sizes = file("sizes.db");
  make_database(sizes, 3);
  make_sqlite(sizes, "UPDATE analyses SET x_size = 1000000 WHERE id = 1;");
  before = read_bytes(sizes);
  expect_input_error([&] { CaseRecorder(sizes, kKey, kMeta, true); }, sizes,
                     "analysis 1 x: 56 bytes for 1000000 doubles");
  EXPECT_EQ(read_bytes(sizes), before);
}

// NaN is never recorded, nor an inconsistent record; nothing is written and no id is used.
TEST_F(Recorder, RejectsNaNAndInconsistentRecords) {
  CaseRecorder rec(file("nan.db"), kKey, kMeta, false);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  auto a = make_analysis(0);
  a.values(1) = nan;
  EXPECT_THROW(rec.record_analysis(a), std::invalid_argument);
  a = make_analysis(0);
  a.gradient(2, 3) = nan;
  EXPECT_THROW(rec.record_analysis(a), std::invalid_argument);
  a = make_analysis(0);
  a.x(0) = nan;
  EXPECT_THROW(rec.record_analysis(a), std::invalid_argument);
  a = make_analysis(0);
  a.timing_s[0].second = nan;
  EXPECT_THROW(rec.record_analysis(a), std::invalid_argument);
  a = make_analysis(0);
  a.ok = false;  // a failed analysis with values
  a.failure = "no trim";
  EXPECT_THROW(rec.record_analysis(a), std::invalid_argument);
  a = make_analysis(0);
  a.values.resize(2);  // two values for three functions
  EXPECT_THROW(rec.record_analysis(a), std::invalid_argument);
  a = make_analysis(0);
  a.gradient.resize(3, 2);  // not functions × variables
  EXPECT_THROW(rec.record_analysis(a), std::invalid_argument);
  EXPECT_EQ(a.id, -1);
  IterationRecord it;
  it.objective = nan;
  EXPECT_THROW(rec.record_iteration(it), std::invalid_argument);
  EXPECT_TRUE(rec.analyses().empty());
  EXPECT_TRUE(rec.iterations().empty());
  a = make_analysis(0);
  rec.record_analysis(a);
  EXPECT_EQ(a.id, 0);
  EXPECT_THROW(CaseRecorder(file("bad_meta.db"), kKey, "{not json", false), std::invalid_argument);
  EXPECT_FALSE(fs::exists(file("bad_meta.db")));
}

// Movable, not copyable; a moved-to recorder carries on.
static_assert(!std::is_copy_constructible_v<CaseRecorder> && !std::is_copy_assignable_v<CaseRecorder>);
static_assert(std::is_nothrow_move_constructible_v<CaseRecorder> &&
              std::is_nothrow_move_assignable_v<CaseRecorder>);
TEST_F(Recorder, MovedRecorderCarriesOn) {
  CaseRecorder rec(file("move.db"), kKey, kMeta, false);
  auto a = make_analysis(0);
  rec.record_analysis(a);
  CaseRecorder moved(std::move(rec));
  auto b = make_analysis(1);
  moved.record_analysis(b);
  EXPECT_EQ(b.id, 1);
  EXPECT_EQ(moved.path(), file("move.db"));
  ASSERT_EQ(moved.analyses().size(), 2u);
  expect_same(moved.analyses()[1], b);
}
