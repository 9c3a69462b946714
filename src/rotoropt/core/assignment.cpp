#include "rotoropt/core/assignment.hpp"

#include <fmt/format.h>

#include <cmath>
#include <limits>
#include <stdexcept>

#include "rotoropt/core/errors.hpp"

namespace rotoropt {

// O(n² m) shortest augmenting path with row and column potentials.
std::vector<int> solve_assignment(const Eigen::MatrixXd& cost_in) {
  const int n = static_cast<int>(cost_in.rows()), m = static_cast<int>(cost_in.cols());
  // A caller's bug, not the user's: both callers build at least as many columns as rows.
  if (n > m) throw std::invalid_argument("solve_assignment: more rows than columns");
  // NaN compares false with everything, so the search below would never find a column: refuse it.
  double scale = 0.0;
  for (int j = 0; j < m; ++j)
    for (int i = 0; i < n; ++i) {
      if (!std::isfinite(cost_in(i, j)))
        throw ConvergenceError(fmt::format("assignment: non-finite cost at row {}, column {}", i + 1, j + 1));
      scale = std::max(scale, std::abs(cost_in(i, j)));
    }
  // Scaling keeps the optimum and keeps the potentials' sums (≤ 2n·max|cost|) from overflowing.
  const Eigen::MatrixXd cost = scale > 1.0 ? Eigen::MatrixXd(cost_in / scale) : cost_in;
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<double> u(n + 1, 0.0), v(m + 1, 0.0);
  std::vector<int> p(m + 1, 0), way(m + 1, 0);  // p[j]: row (1-based) matched to column j
  for (int i = 1; i <= n; ++i) {
    p[0] = i;
    int j0 = 0;
    std::vector<double> minv(m + 1, inf);
    std::vector<bool> used(m + 1, false);
    // Each pass marks one more column used, so at most m passes reach a free column.
    for (int pass = 0;; ++pass) {
      if (pass > m) throw std::logic_error("solve_assignment: no augmenting path");
      used[j0] = true;
      const int i0 = p[j0];
      double delta = inf;
      int j1 = 0;
      for (int j = 1; j <= m; ++j) {
        if (used[j]) continue;
        const double cur = cost(i0 - 1, j - 1) - u[i0] - v[j];
        if (cur < minv[j]) minv[j] = cur, way[j] = j0;
        if (minv[j] < delta) delta = minv[j], j1 = j;
      }
      if (j1 == 0) throw std::logic_error("solve_assignment: no augmenting path");
      for (int j = 0; j <= m; ++j) {
        if (used[j])
          u[p[j]] += delta, v[j] -= delta;
        else
          minv[j] -= delta;
      }
      j0 = j1;
      if (p[j0] == 0) break;
    }
    do {
      const int j1 = way[j0];
      p[j0] = p[j1];
      j0 = j1;
    } while (j0 != 0);
  }
  std::vector<int> row_to_col(n, -1);
  for (int j = 1; j <= m; ++j)
    if (p[j] != 0) row_to_col[p[j] - 1] = j - 1;
  return row_to_col;
}

}  // namespace rotoropt
