// A crash-safe case recorder for the optimizer, in the manner of OpenMDAO's SqliteRecorder: every
// analysis (design point, function values, gradients, timing) and every optimizer iteration is written
// to an SQLite database, one committed transaction per record, so that an optimization killed at any
// moment (kill -9) can be resumed by replaying the analyses it had finished. Doubles are stored bit for
// bit (raw IEEE-754 binary64, little-endian, in BLOBs), so the replay reaches the same optimum exactly.
// Schema, guarantees and errors: docs/recorder.md.
#pragma once

#include <Eigen/Core>
#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace rotoropt::recorder {

// The database's format name and schema version (table `meta`).
inline constexpr const char* kFormatName = "rotoropt-recorder";
inline constexpr int kSchemaVersion = 1;

// One analysis at one design point (and its gradients, if computed).
struct AnalysisRecord {
  int id = -1;          // assigned by the recorder, 0, 1, 2, ... in order of recording
  Eigen::VectorXd x;    // the optimizer's free design vector
  bool ok = true;       // false: the analysis failed (no trim, ...)
  std::string failure;  // why (empty when ok)
  std::vector<std::string> functions;
  Eigen::VectorXd values;                                // one per function (empty when !ok)
  Eigen::MatrixXd gradient;                              // functions × variables; 0×0 when not computed
  std::vector<std::pair<std::string, double>> timing_s;  // stage → seconds
};

// One iteration of the optimizer.
struct IterationRecord {
  int iteration = 0;
  double objective = 0.0, max_constraint = 0.0, step = 0.0, elapsed_s = 0.0;
  std::vector<int> active;  // active constraint indices
  int analyses = 0;
  bool feasible = false;
  Eigen::VectorXd x;
};

class CaseRecorder {
 public:
  struct Impl;
  // Opens the recorder database `path` for the case identified by `case_key` (the caller passes a hash
  // of the case text and the optimizer settings). `metadata` is a JSON text (case path, optimizer,
  // variable and function names, ...) stored once, when the database is created; on resume it is not
  // written again (metadata() returns the stored one).
  //  - resume == false: `path` must not exist; it is created.
  //  - resume == true: `path` must exist, be an intact rotoropt recorder database of this schema
  //    version, and hold the same case_key. Nothing is written before all the checks pass, and a
  //    database that fails one is left as it was.
  // Bad or mismatched databases: rotoropt::InputError, one line naming the file and the problem.
  // Invalid `metadata` JSON: std::invalid_argument. Failures of the file system: std::runtime_error.
  CaseRecorder(const std::string& path, const std::string& case_key, const std::string& metadata,
               bool resume);
  ~CaseRecorder();
  CaseRecorder(CaseRecorder&&) noexcept;
  CaseRecorder& operator=(CaseRecorder&&) noexcept;
  CaseRecorder(const CaseRecorder&) = delete;
  CaseRecorder& operator=(const CaseRecorder&) = delete;

  // Records `r` in its own transaction, committed (and synced) when this returns, and sets r.id.
  // std::invalid_argument, with nothing written, for a record that is not consistent: a NaN anywhere
  // (a failed analysis has ok = false and no values), values.size() != functions.size() when ok,
  // values or gradient on a failed analysis, a failure text on a successful one, a gradient that is
  // neither 0×0 nor functions × x.size(), a NaN in the timing.
  void record_analysis(AnalysisRecord& r);
  // std::invalid_argument for a NaN in the objective, max_constraint, step, elapsed_s or x.
  void record_iteration(const IterationRecord& r);

  std::vector<AnalysisRecord> analyses() const;     // in recording order (id 0, 1, ...)
  std::vector<IterationRecord> iterations() const;  // in recording order
  std::string metadata() const;
  const std::string& case_key() const;
  const std::string& path() const;

  // For tests of crash safety only: called inside every record's transaction after its rows are
  // written and before COMMIT (a test raises SIGKILL there). Empty function: no hook.
  void set_before_commit_hook(std::function<void()> hook);

 private:
  std::unique_ptr<Impl> impl_;
};

// Everything a finished or interrupted run recorded, for reports. The database is checked as for a
// resume (InputError, one line naming the file, for a missing, corrupt, truncated or foreign one), for
// any case key, and left exactly as it was: nothing is written.
struct RecordedRun {
  std::string case_key, metadata;
  std::vector<AnalysisRecord> analyses;
  std::vector<IterationRecord> iterations;
};
RecordedRun read_recorder(const std::string& path);

}  // namespace rotoropt::recorder
