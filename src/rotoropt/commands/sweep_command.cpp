// `rotoropt sweep` (docs/sweep.md): the full analysis with stability at every point of a grid of case
// values, in parallel, into DIR/sweep.csv and DIR/sweep.json. The checks, the points and the rows are
// sweep_rows.cpp's (shared with the Python package's studies).
#include <fmt/format.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <filesystem>
#include <iostream>
#include <thread>

#include "rotoropt/commands/commands.hpp"
#include "rotoropt/commands/sweep_grid.hpp"
#include "rotoropt/commands/sweep_rows.hpp"
#include "rotoropt/core/errors.hpp"
#include "rotoropt/core/output.hpp"
#include "rotoropt/input/toml_reader.hpp"

namespace rotoropt::commands {

namespace {
namespace fs = std::filesystem;
using Json = nlohmann::ordered_json;
}  // namespace

int sweep(const std::string& case_path, const SweepCommandOptions& o, std::ostream& log) {
  // Everything is read and checked before anything is analysed or written (the grid first, then the
  // output directory's name, then the case: the order of the messages).
  if (o.parameters.empty())
    throw InputError("--parameter: give at least one, KEY=START:STOP:STEP or KEY=v1,v2,...");
  {
    std::vector<sweep_grid::Parameter> parameters;
    for (const std::string& text : o.parameters) parameters.push_back(sweep_grid::parse_parameter(text));
    sweep_grid::grid_size(parameters);
  }
  if (o.out_dir.empty()) throw InputError("--out: the directory for sweep.csv and sweep.json is needed");

  constexpr std::uintmax_t kMaxCaseFileBytes = 100u << 20;
  const sweep_rows::Sweep s =
      sweep_rows::prepare(case_path, input::reader::read_text_file(case_path, kMaxCaseFileBytes),
                          o.parameters, o.condition, o.elements);
  if (s.notice) std::cerr << *s.notice << "\n";
  std::error_code ec;
  fs::create_directories(o.out_dir, ec);
  if (ec || !fs::is_directory(o.out_dir))
    throw InputError(fmt::format("--out: cannot create the directory {} ({})", o.out_dir,
                                 ec ? ec.message() : "a file is in the way"));

  // The points, each stored at its index: the output does not depend on the thread count.
  const int threads =
      o.threads > 0 ? o.threads : std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  const std::size_t n_points = s.n_points;
  std::vector<sweep_rows::PointResult> results(n_points);
  tbb::task_arena arena(threads);
  arena.execute([&] {
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n_points, 1),
                      [&](const tbb::blocked_range<std::size_t>& r) {
                        for (std::size_t i = r.begin(); i != r.end(); ++i)
                          results[i] = sweep_rows::analyse_point(s, i);
                      });
  });

  sweep_rows::Table t = sweep_rows::table(s, results);
  const Json doc = sweep_rows::document(s, t, o.program, case_path, o.condition);
  require_finite(doc, "sweep.json");
  write_file_atomic((fs::path(o.out_dir) / "sweep.csv").string(), t.csv);
  write_file_atomic((fs::path(o.out_dir) / "sweep.json").string(), doc.dump(1) + "\n");

  log << fmt::format("sweep of {}: {} point{}, {} ok, {} failed, into {}\n", case_path, n_points,
                     n_points == 1 ? "" : "s", t.n_ok, n_points - t.n_ok, o.out_dir);
  log << t.failures;
  return 0;
}

}  // namespace rotoropt::commands
