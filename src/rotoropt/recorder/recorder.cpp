#include "rotoropt/recorder/recorder.hpp"

#include <fcntl.h>
#include <sqlite3.h>
#include <unistd.h>

#include <bit>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <ctime>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <system_error>

#include "rotoropt/core/errors.hpp"
#include "rotoropt/recorder/record_encoding.hpp"

namespace rotoropt::recorder {

namespace {

namespace fs = std::filesystem;
using namespace encoding;

// PRAGMA application_id: "ROTO" — lets `file` and other tools tell the database from other SQLite files.
constexpr int kApplicationId = 0x524F544F;

// The schema, version 1. Every double is a BLOB of raw IEEE-754 binary64 values, little-endian, with
// the sizes in their own columns: a REAL column would not do, since SQLite stores a REAL with no
// fractional part as an integer (-0.0 would come back as +0.0) and turns NaN into NULL.
constexpr const char* kSchema = R"sql(
CREATE TABLE meta (
  format TEXT NOT NULL,
  schema_version INTEGER NOT NULL,
  case_key TEXT NOT NULL,
  metadata TEXT NOT NULL,
  created TEXT NOT NULL
);
CREATE TABLE analyses (
  id INTEGER PRIMARY KEY,
  ok INTEGER NOT NULL,
  failure TEXT NOT NULL,
  functions TEXT NOT NULL,
  x_size INTEGER NOT NULL,
  x BLOB,
  values_size INTEGER NOT NULL,
  f_values BLOB,
  gradient_rows INTEGER NOT NULL,
  gradient_cols INTEGER NOT NULL,
  gradient BLOB,
  timing_stages TEXT NOT NULL,
  timing_s BLOB
);
CREATE TABLE iterations (
  seq INTEGER PRIMARY KEY,
  iteration INTEGER NOT NULL,
  objective BLOB NOT NULL,
  max_constraint BLOB NOT NULL,
  step BLOB NOT NULL,
  elapsed_s BLOB NOT NULL,
  active TEXT NOT NULL,
  analyses INTEGER NOT NULL,
  feasible INTEGER NOT NULL,
  x_size INTEGER NOT NULL,
  x BLOB
);
)sql";

constexpr const char* kSelectAnalyses =
    "SELECT id, ok, failure, functions, x_size, x, values_size, f_values, gradient_rows, gradient_cols, "
    "gradient, timing_stages, timing_s FROM analyses ORDER BY id";
constexpr const char* kSelectIterations =
    "SELECT seq, iteration, objective, max_constraint, step, elapsed_s, active, analyses, feasible, x_size, "
    "x FROM iterations ORDER BY seq";
constexpr const char* kSelectMeta = "SELECT format, schema_version, case_key, metadata, created FROM meta";

// ---- thin RAII over the C API ----

struct Stmt {
  sqlite3_stmt* s = nullptr;
  Stmt() = default;
  Stmt(const Stmt&) = delete;
  Stmt& operator=(const Stmt&) = delete;
  ~Stmt() { sqlite3_finalize(s); }
};

}  // namespace

struct CaseRecorder::Impl {
  std::string path;
  std::string case_key;
  sqlite3* db = nullptr;
  int next_id = 0;
  std::function<void()> hook;
  bool had_wal = false, had_shm = false;  // side files present before open_existing

  ~Impl() { close(); }
  void close() {
    if (db) sqlite3_close_v2(db);
    db = nullptr;
  }

  // Bad input: "PATH: recorder database: PROBLEM".
  [[noreturn]] void bad(const std::string& problem) const {
    throw InputError(path + ": recorder database: " + problem);
  }
  std::string sqlite_message(int rc) const {
    std::string m = db ? sqlite3_errmsg(db) : sqlite3_errstr(rc);
    for (char& c : m)
      if (c == '\n' || c == '\r') c = ' ';
    return m;
  }
  // A failure while writing (disk full, I/O error): not bad input.
  [[noreturn]] void fail(const std::string& what, int rc) const {
    throw std::runtime_error(path + ": recorder database: " + what + ": " + sqlite_message(rc));
  }

  void exec(const char* sql, const char* what) {
    char* err = nullptr;
    const int rc = sqlite3_exec(db, sql, nullptr, nullptr, &err);
    sqlite3_free(err);
    if (rc != SQLITE_OK) fail(what, rc);
  }
  // For reading: any SQLite error reading an existing database is bad input.
  void prepare_read(Stmt& st, const char* sql, const char* what) const {
    const int rc = sqlite3_prepare_v2(db, sql, -1, &st.s, nullptr);
    if (rc != SQLITE_OK) bad_read(what, rc);
  }
  void prepare_write(Stmt& st, const char* sql) {
    const int rc = sqlite3_prepare_v2(db, sql, -1, &st.s, nullptr);
    if (rc != SQLITE_OK) fail("preparing a statement", rc);
  }
  int step_read(Stmt& st, const char* what) const {
    const int rc = sqlite3_step(st.s);
    if (rc != SQLITE_ROW && rc != SQLITE_DONE) bad_read(what, rc);
    return rc;
  }
  [[noreturn]] void bad_read(const std::string& what, int rc) const {
    const std::string m = sqlite_message(rc);
    if ((rc & 0xFF) == SQLITE_CORRUPT) bad("corrupt or truncated (" + m + ")");
    if ((rc & 0xFF) == SQLITE_NOTADB) bad("not a readable SQLite database (" + m + ")");
    bad(what + " (" + m + ")");
  }

  std::string text(Stmt& st, int col) const {
    const unsigned char* t = sqlite3_column_text(st.s, col);
    return t ? std::string(reinterpret_cast<const char*>(t), size_t(sqlite3_column_bytes(st.s, col))) : "";
  }
  // Reads a rows × cols array of doubles from a BLOB column into `out` (resized only once the BLOB's
  // length has been checked against the recorded sizes, so that a bad size allocates nothing).
  template <class M>
  void doubles(Stmt& st, int col, std::int64_t rows, std::int64_t cols, M& out,
               const std::string& where) const {
    constexpr std::int64_t kMax = std::int64_t(1) << 28;  // 2 GiB of doubles
    if (rows < 0 || cols < 0 || rows > kMax || cols > kMax || rows * cols > kMax) bad(where + ": bad size");
    const std::int64_t n = rows * cols;
    const int type = sqlite3_column_type(st.s, col);
    if (type != SQLITE_BLOB && !(type == SQLITE_NULL && n == 0)) bad(where + ": not a BLOB");
    const void* p = sqlite3_column_blob(st.s, col);
    const std::int64_t bytes = sqlite3_column_bytes(st.s, col);
    if (bytes != 8 * n)
      bad(where + ": " + std::to_string(bytes) + " bytes for " + std::to_string(n) + " doubles");
    out.resize(rows, cols);
    if (n > 0) decode(static_cast<const unsigned char*>(p), n, out.data());
  }
  double scalar(Stmt& st, int col, const std::string& where) const {
    Eigen::VectorXd d;
    doubles(st, col, 1, 1, d, where);
    return d(0);
  }
  nlohmann::json json(Stmt& st, int col, const std::string& where) const {
    try {
      return nlohmann::json::parse(text(st, col));
    } catch (const nlohmann::json::exception&) {
      bad(where + ": not valid JSON");
    }
  }

  void bind_blob(Stmt& st, int col, const std::string& bytes) {
    static const char empty = 0;  // a zero-length BLOB, not NULL
    const int rc = sqlite3_bind_blob(st.s, col, bytes.empty() ? &empty : bytes.data(), int(bytes.size()),
                                     SQLITE_TRANSIENT);
    if (rc != SQLITE_OK) fail("binding a value", rc);
  }
  void bind_text(Stmt& st, int col, const std::string& t) {
    const int rc = sqlite3_bind_text(st.s, col, t.data(), int(t.size()), SQLITE_TRANSIENT);
    if (rc != SQLITE_OK) fail("binding a value", rc);
  }
  void bind_int(Stmt& st, int col, std::int64_t v) {
    const int rc = sqlite3_bind_int64(st.s, col, v);
    if (rc != SQLITE_OK) fail("binding a value", rc);
  }

  // Runs `insert` as one transaction, committed before returning.
  template <class F>
  void transaction(F&& insert) {
    exec("BEGIN IMMEDIATE", "beginning a transaction");
    try {
      insert();
      if (hook) hook();
    } catch (...) {
      sqlite3_exec(db, "ROLLBACK", nullptr, nullptr, nullptr);
      throw;
    }
    const int rc = sqlite3_exec(db, "COMMIT", nullptr, nullptr, nullptr);
    if (rc != SQLITE_OK) {
      const std::string m = sqlite_message(rc);
      sqlite3_exec(db, "ROLLBACK", nullptr, nullptr, nullptr);
      throw std::runtime_error(path + ": recorder database: committing: " + m);
    }
  }

  void set_pragmas() {
    // WAL: a commit appends to the -wal file and never rewrites the database in place, so a process
    // killed at any moment leaves the database with exactly the transactions that had committed.
    // synchronous=FULL: each commit is also fsync'ed before it returns. WAL with NORMAL already
    // survives the death of the process (the committed frames are in the OS's page cache); FULL also
    // survives a power loss or an OS crash, and the cost, one fsync per record, is nothing against an
    // analysis that takes seconds.
    Stmt st;
    prepare_write(st, "PRAGMA journal_mode=WAL");
    if (sqlite3_step(st.s) != SQLITE_ROW) fail("setting WAL mode", SQLITE_ERROR);
    if (text(st, 0) != "wal") fail("setting WAL mode (got " + text(st, 0) + ")", SQLITE_ERROR);
    exec("PRAGMA synchronous=FULL", "setting synchronous=FULL");
  }

  void open(int flags) {
    const int rc = sqlite3_open_v2(path.c_str(), &db, flags, nullptr);
    if (rc != SQLITE_OK) {
      const std::string m = sqlite_message(rc);
      close();
      bad("cannot open (" + m + ")");
    }
    sqlite3_extended_result_codes(db, 1);
    sqlite3_busy_timeout(db, 5000);
  }

  void create(const std::string& metadata) {
    std::error_code ec;
    if (fs::exists(path, ec) || fs::is_symlink(path, ec))
      bad("exists; pass --resume to continue it or choose another --out");
    if (fs::exists(path + "-wal", ec))
      bad("a stale write-ahead log " + path + "-wal exists without its database; remove it");
    // Create the file exclusively, so that a file made by someone else in the meantime is not taken.
    const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
    if (fd < 0) {
      if (errno == EEXIST) bad("exists; pass --resume to continue it or choose another --out");
      throw std::runtime_error(path + ": recorder database: cannot create: " +
                               std::error_code(errno, std::generic_category()).message());
    }
    ::close(fd);
    try {
      open(SQLITE_OPEN_READWRITE);
      set_pragmas();
      exec("BEGIN IMMEDIATE", "beginning a transaction");
      exec(kSchema, "creating the schema");
      exec(("PRAGMA application_id=" + std::to_string(kApplicationId)).c_str(), "setting application_id");
      exec(("PRAGMA user_version=" + std::to_string(kSchemaVersion)).c_str(), "setting user_version");
      Stmt st;
      prepare_write(
          st, "INSERT INTO meta (format, schema_version, case_key, metadata, created) VALUES (?,?,?,?,?)");
      bind_text(st, 1, kFormatName);
      bind_int(st, 2, kSchemaVersion);
      bind_text(st, 3, case_key);
      bind_text(st, 4, metadata);
      bind_text(st, 5, utc_now());
      if (sqlite3_step(st.s) != SQLITE_DONE) fail("writing the meta table", SQLITE_ERROR);
      exec("COMMIT", "committing the schema");
    } catch (...) {
      // The file is ours and holds no record: leave nothing behind.
      close();
      fs::remove(path, ec);
      fs::remove(path + "-wal", ec);
      fs::remove(path + "-shm", ec);
      throw;
    }
  }

  // Opens an existing database and checks it (check_key: also its case key). keep_open == false: for
  // reading only; the database is closed again, untouched, once its records are read.
  void open_existing(bool check_key) {
    std::error_code ec;
    const fs::file_status status = fs::status(path, ec);
    if (!fs::exists(status)) bad("does not exist; nothing to resume (leave out --resume to start a new one)");
    if (!fs::is_regular_file(status)) bad("not a regular file");
    had_wal = fs::exists(path + "-wal", ec), had_shm = fs::exists(path + "-shm", ec);
    open(SQLITE_OPEN_READWRITE);
    // Until every check has passed, closing must not checkpoint a write-ahead log into the database.
    sqlite3_db_config(db, SQLITE_DBCONFIG_NO_CKPT_ON_CLOSE, 1, nullptr);
    try {
      check(check_key);
    } catch (...) {
      close();
      // Remove only the (empty) side files that opening created.
      if (!had_wal && fs::exists(path + "-wal", ec) && fs::file_size(path + "-wal", ec) == 0)
        fs::remove(path + "-wal", ec);
      if (!had_shm) fs::remove(path + "-shm", ec);
      throw;
    }
  }
  void resume() {
    open_existing(true);
    sqlite3_db_config(db, SQLITE_DBCONFIG_NO_CKPT_ON_CLOSE, 0, nullptr);
    set_pragmas();
  }

  // The checks of a database to resume; reads only.
  void check(bool check_key) {
    {
      Stmt st;
      prepare_read(st, "PRAGMA application_id", "not a readable SQLite database");
      step_read(st, "not a readable SQLite database");
      if (sqlite3_column_int(st.s, 0) != kApplicationId)
        bad("not a rotoropt recorder database (application_id)");
    }
    {
      Stmt st;
      prepare_read(st, "PRAGMA integrity_check(10)", "integrity check failed");
      std::string problems;
      while (step_read(st, "corrupt or truncated") == SQLITE_ROW) {
        const std::string row = text(st, 0);
        if (row != "ok") problems += (problems.empty() ? "" : "; ") + row;
      }
      for (char& c : problems)
        if (c == '\n' || c == '\r') c = ' ';
      if (!problems.empty()) bad("corrupt or truncated (integrity check: " + problems + ")");
    }
    {
      Stmt st;
      prepare_read(st, kSelectMeta, "not a rotoropt recorder database (no meta table of this schema)");
      if (step_read(st, "reading the meta table") != SQLITE_ROW) bad("the meta table is empty");
      if (text(st, 0) != kFormatName) bad("not a rotoropt recorder database (format '" + text(st, 0) + "')");
      if (sqlite3_column_int(st.s, 1) != kSchemaVersion)
        bad("schema version " + text(st, 1) + ", this program reads version " +
            std::to_string(kSchemaVersion));
      const std::string stored = text(st, 2);
      if (!check_key) case_key = stored;
      if (stored != case_key)
        bad("case key mismatch: the database records case key '" + stored + "', this run's case key is '" +
            case_key + "' (the case text or the optimizer settings changed)");
      if (step_read(st, "reading the meta table") != SQLITE_DONE) bad("the meta table has more than one row");
    }
    // Every record must read back (sizes, BLOB lengths, JSON), with ids 0, 1, 2, ...
    const auto a = read_analyses();
    for (size_t i = 0; i < a.size(); ++i)
      if (a[i].id != int(i)) bad("analysis ids are not 0, 1, 2, ... (id " + std::to_string(a[i].id) + ")");
    next_id = int(a.size());
    read_iterations();
  }

  std::vector<AnalysisRecord> read_analyses() const {
    Stmt st;
    prepare_read(st, kSelectAnalyses, "no analyses table of this schema");
    std::vector<AnalysisRecord> out;
    while (step_read(st, "reading the analyses") == SQLITE_ROW) {
      AnalysisRecord r;
      r.id = sqlite3_column_int(st.s, 0);
      const std::string where = "analysis " + std::to_string(r.id);
      r.ok = sqlite3_column_int(st.s, 1) != 0;
      r.failure = text(st, 2);
      const auto functions = json(st, 3, where + " functions");
      const auto stages = json(st, 11, where + " timing_stages");
      if (!functions.is_array() || !stages.is_array())
        bad(where + ": functions or timing_stages not an array");
      for (const auto& f : functions) {
        if (!f.is_string()) bad(where + ": a function name is not a string");
        r.functions.push_back(f.get<std::string>());
      }
      const auto nx = sqlite3_column_int64(st.s, 4), nv = sqlite3_column_int64(st.s, 6);
      const auto gr = sqlite3_column_int64(st.s, 8), gc = sqlite3_column_int64(st.s, 9);
      doubles(st, 5, nx, 1, r.x, where + " x");
      doubles(st, 7, nv, 1, r.values, where + " values");
      doubles(st, 10, gr, gc, r.gradient, where + " gradient");  // column-major
      Eigen::VectorXd t;
      doubles(st, 12, std::int64_t(stages.size()), 1, t, where + " timing_s");
      for (size_t i = 0; i < stages.size(); ++i) {
        if (!stages[i].is_string()) bad(where + ": a timing stage is not a string");
        r.timing_s.emplace_back(stages[i].get<std::string>(), t(Eigen::Index(i)));
      }
      out.push_back(std::move(r));
    }
    return out;
  }

  std::vector<IterationRecord> read_iterations() const {
    Stmt st;
    prepare_read(st, kSelectIterations, "no iterations table of this schema");
    std::vector<IterationRecord> out;
    while (step_read(st, "reading the iterations") == SQLITE_ROW) {
      IterationRecord r;
      const std::string where = "iteration record " + std::to_string(sqlite3_column_int64(st.s, 0));
      r.iteration = sqlite3_column_int(st.s, 1);
      r.objective = scalar(st, 2, where + " objective");
      r.max_constraint = scalar(st, 3, where + " max_constraint");
      r.step = scalar(st, 4, where + " step");
      r.elapsed_s = scalar(st, 5, where + " elapsed_s");
      const auto active = json(st, 6, where + " active");
      if (!active.is_array()) bad(where + ": active is not an array");
      for (const auto& a : active) {
        if (!a.is_number_integer()) bad(where + ": an active index is not an integer");
        r.active.push_back(a.get<int>());
      }
      r.analyses = sqlite3_column_int(st.s, 7);
      r.feasible = sqlite3_column_int(st.s, 8) != 0;
      const auto nx = sqlite3_column_int64(st.s, 9);
      doubles(st, 10, nx, 1, r.x, where + " x");
      out.push_back(std::move(r));
    }
    return out;
  }
};

CaseRecorder::CaseRecorder(const std::string& path, const std::string& case_key, const std::string& metadata,
                           bool resume)
    : impl_(std::make_unique<Impl>()) {
  if (!nlohmann::json::accept(metadata)) throw std::invalid_argument("recorder: metadata is not valid JSON");
  impl_->path = path;
  impl_->case_key = case_key;
  if (resume)
    impl_->resume();
  else
    impl_->create(metadata);
}

CaseRecorder::~CaseRecorder() = default;
CaseRecorder::CaseRecorder(CaseRecorder&&) noexcept = default;
CaseRecorder& CaseRecorder::operator=(CaseRecorder&&) noexcept = default;

void CaseRecorder::record_analysis(AnalysisRecord& r) {
  const auto nx = r.x.size();
  if (has_nan(r.x)) throw std::invalid_argument("recorder: NaN in the design vector");
  if (has_nan(r.values) || has_nan(r.gradient))
    throw std::invalid_argument("recorder: NaN in an analysis (record a failed analysis with ok = false)");
  if (r.ok) {
    if (!r.failure.empty())
      throw std::invalid_argument("recorder: a successful analysis with a failure text");
    if (r.values.size() != Eigen::Index(r.functions.size()))
      throw std::invalid_argument("recorder: " + std::to_string(r.values.size()) + " values for " +
                                  std::to_string(r.functions.size()) + " functions");
    if (r.gradient.size() != 0 &&
        (r.gradient.rows() != Eigen::Index(r.functions.size()) || r.gradient.cols() != nx))
      throw std::invalid_argument("recorder: the gradient is not functions × variables");
  } else if (r.values.size() != 0 || r.gradient.size() != 0) {
    throw std::invalid_argument("recorder: a failed analysis with values or a gradient");
  }
  if (r.gradient.size() == 0 && (r.gradient.rows() != 0 || r.gradient.cols() != 0))
    throw std::invalid_argument("recorder: an empty gradient must be 0×0");
  std::vector<double> t;
  nlohmann::json stages = nlohmann::json::array();
  for (const auto& [stage, s] : r.timing_s) {
    if (std::isnan(s)) throw std::invalid_argument("recorder: NaN in the timing of " + stage);
    stages.push_back(stage);
    t.push_back(s);
  }
  nlohmann::json functions = nlohmann::json::array();
  for (const auto& f : r.functions) functions.push_back(f);
  const std::string functions_text = json_text(functions), stages_text = json_text(stages);

  auto& m = *impl_;
  const int id = m.next_id;
  m.transaction([&] {
    Stmt st;
    m.prepare_write(st,
                    "INSERT INTO analyses (id, ok, failure, functions, x_size, x, values_size, f_values, "
                    "gradient_rows, gradient_cols, gradient, timing_stages, timing_s) "
                    "VALUES (?,?,?,?,?,?,?,?,?,?,?,?,?)");
    m.bind_int(st, 1, id);
    m.bind_int(st, 2, r.ok ? 1 : 0);
    m.bind_text(st, 3, r.failure);
    m.bind_text(st, 4, functions_text);
    m.bind_int(st, 5, nx);
    m.bind_blob(st, 6, encode(r.x.data(), nx));
    m.bind_int(st, 7, r.values.size());
    m.bind_blob(st, 8, encode(r.values.data(), r.values.size()));
    m.bind_int(st, 9, r.gradient.rows());
    m.bind_int(st, 10, r.gradient.cols());
    m.bind_blob(st, 11, encode(r.gradient.data(), r.gradient.size()));  // column-major
    m.bind_text(st, 12, stages_text);
    m.bind_blob(st, 13, encode(t.data(), Eigen::Index(t.size())));
    const int rc = sqlite3_step(st.s);
    if (rc != SQLITE_DONE) m.fail("writing an analysis", rc);
  });
  m.next_id = id + 1;
  r.id = id;
}

void CaseRecorder::record_iteration(const IterationRecord& r) {
  if (std::isnan(r.objective) || std::isnan(r.max_constraint) || std::isnan(r.step) ||
      std::isnan(r.elapsed_s) || has_nan(r.x))
    throw std::invalid_argument("recorder: NaN in an iteration record");
  nlohmann::json active = nlohmann::json::array();
  for (int a : r.active) active.push_back(a);
  const std::string active_text = json_text(active);
  auto& m = *impl_;
  m.transaction([&] {
    Stmt st;
    m.prepare_write(st,
                    "INSERT INTO iterations (iteration, objective, max_constraint, step, elapsed_s, active, "
                    "analyses, feasible, x_size, x) VALUES (?,?,?,?,?,?,?,?,?,?)");
    m.bind_int(st, 1, r.iteration);
    m.bind_blob(st, 2, encode(&r.objective, 1));
    m.bind_blob(st, 3, encode(&r.max_constraint, 1));
    m.bind_blob(st, 4, encode(&r.step, 1));
    m.bind_blob(st, 5, encode(&r.elapsed_s, 1));
    m.bind_text(st, 6, active_text);
    m.bind_int(st, 7, r.analyses);
    m.bind_int(st, 8, r.feasible ? 1 : 0);
    m.bind_int(st, 9, r.x.size());
    m.bind_blob(st, 10, encode(r.x.data(), r.x.size()));
    const int rc = sqlite3_step(st.s);
    if (rc != SQLITE_DONE) m.fail("writing an iteration", rc);
  });
}

std::vector<AnalysisRecord> CaseRecorder::analyses() const {
  return impl_->read_analyses();
}
std::vector<IterationRecord> CaseRecorder::iterations() const {
  return impl_->read_iterations();
}

std::string CaseRecorder::metadata() const {
  Stmt st;
  impl_->prepare_read(st, kSelectMeta, "no meta table");
  if (impl_->step_read(st, "reading the meta table") != SQLITE_ROW) impl_->bad("the meta table is empty");
  return impl_->text(st, 3);
}

const std::string& CaseRecorder::case_key() const {
  return impl_->case_key;
}
const std::string& CaseRecorder::path() const {
  return impl_->path;
}

RecordedRun read_recorder(const std::string& path) {
  CaseRecorder::Impl impl;
  impl.path = path;
  impl.open_existing(false);
  RecordedRun run;
  run.case_key = impl.case_key;
  run.analyses = impl.read_analyses();
  run.iterations = impl.read_iterations();
  {
    Stmt st;
    impl.prepare_read(st, kSelectMeta, "no meta table");
    if (impl.step_read(st, "reading the meta table") != SQLITE_ROW) impl.bad("the meta table is empty");
    run.metadata = impl.text(st, 3);
  }
  // Closing leaves the database as it was: no checkpoint of a write-ahead log of a killed run, and the
  // empty side files that opening made are removed.
  const bool had_shm = impl.had_shm;
  impl.close();
  std::error_code ec;
  if (!had_shm) fs::remove(path + "-shm", ec);
  if (!impl.had_wal && fs::exists(path + "-wal", ec) && fs::file_size(path + "-wal", ec) == 0)
    fs::remove(path + "-wal", ec);
  return run;
}

void CaseRecorder::set_before_commit_hook(std::function<void()> hook) {
  impl_->hook = std::move(hook);
}

}  // namespace rotoropt::recorder
