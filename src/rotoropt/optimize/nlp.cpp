#include "rotoropt/optimize/nlp.hpp"

#include "rotoropt/core/errors.hpp"
#include "rotoropt/optimize/ipopt_plugin.hpp"

#include <dlfcn.h>
#include <fmt/format.h>
#include <nlopt.h>
#include <Eigen/QR>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <limits>
#include <stdexcept>
#include <utility>
#include <vector>

namespace rotoropt::optimize {

Algorithm parse_algorithm(const std::string& name) {
  if (name == "slsqp") return Algorithm::slsqp;
  if (name == "ccsaq") return Algorithm::ccsaq;
  if (name == "ipopt") return Algorithm::ipopt;
  throw std::invalid_argument(fmt::format("unknown optimizer '{}' (known: slsqp, ccsaq, ipopt)", name));
}

std::string algorithm_name(Algorithm a) {
  switch (a) {
    case Algorithm::slsqp:
      return "slsqp";
    case Algorithm::ccsaq:
      return "ccsaq";
    case Algorithm::ipopt:
      return "ipopt";
  }
  throw std::invalid_argument("algorithm_name: not an algorithm");
}

std::string status_name(Status s) {
  switch (s) {
    case Status::converged:
      return "converged";
    case Status::iteration_limit:
      return "iteration limit";
    case Status::infeasible:
      return "infeasible";
    case Status::failed:
      return "failed";
  }
  throw std::invalid_argument("status_name: not a status");
}

namespace {

// max_i g_i; 0 for a problem without constraints (every point feasible, none active).
double max_constraint(const Eigen::VectorXd& g) {
  return g.size() > 0 ? g.maxCoeff() : 0.0;
}

// The evaluations by design vector, every point seen, the iteration log and the choice of the reported
// point, shared by the adapters.
class Driver {
 public:
  Driver(const Problem& p, const Settings& s) : p_(p), s_(s) {}

  // The evaluation at x (cached: a point asked for again, or for its gradients after its values,
  // is not recomputed beyond what is missing).
  const Evaluation& at(const Eigen::VectorXd& x, bool gradients) {
    for (Entry& c : cache_)
      if (c.x == x) {
        if (gradients && c.e.ok && !c.e.has_gradients) fill(c, true);
        return c.e;
      }
    if (cache_.size() >= kCache) cache_.erase(cache_.begin());
    cache_.push_back({x, {}});
    ++result_.evaluations;
    fill(cache_.back(), gradients);
    return cache_.back().e;
  }
  const Evaluation& at(const double* x, bool gradients) {
    return at(Eigen::Map<const Eigen::VectorXd>(x, p_.x0.size()), gradients);
  }

  // A new iterate (for NLopt, an evaluation with gradients): the log line. False once the
  // iteration limit is passed.
  bool iterate(const Eigen::VectorXd& x, double f, double gmax, const std::string& phase = "") {
    Iteration it;
    it.iteration = iterations_;
    it.f = f;
    it.max_constraint = gmax;
    it.step = previous_.size() > 0 ? (x - previous_).cwiseAbs().maxCoeff() : 0.0;
    it.evaluations = result_.evaluations;
    it.x = x;
    it.phase = phase;
    for (const Entry& c : cache_)
      if (c.x == x && c.e.ok)
        for (int i = 0; i < c.e.g.size(); ++i)
          if (c.e.g[i] > -s_.active_tolerance) it.active.push_back(i);
    for (auto p = points_.rbegin(); p != points_.rend(); ++p)
      if (p->x == x) {
        if (p->iteration < 0) p->iteration = iterations_, p->phase = phase;
        break;
      }
    previous_ = x;
    last_iterate_ = x;
    if (s_.on_iteration) s_.on_iteration(it);
    ++iterations_;
    return iterations_ <= s_.max_iterations;
  }

  void message(const std::string& m) const {
    if (s_.on_message) s_.on_message(m);
  }

  // After the optimizer: the restoration of a point within a hair of feasibility that would beat every
  // point within the tolerance, then the reported point.
  Result finish(Status status, std::string message) {
    result_.iterations = std::max(iterations_ - 1, 0);
    result_.message = std::move(message);
    if (status != Status::failed) restore();
    const Point* best = kept();
    if (best == nullptr) {
      result_.status = Status::failed;
      result_.x = p_.x0;
      if (result_.message.empty()) result_.message = "no point could be evaluated";
      return result_;
    }
    // A kept point the log has not shown (a line-search point): shown now, so that the log, the
    // history and the report name the same line.
    if (best->iteration < 0) {
      const Eigen::VectorXd x = best->x;
      iterate(x, best->f, best->gmax, "kept");
      best = kept();
    }
    result_.x = best->x, result_.f = best->f, result_.g = best->g;
    result_.feasible = best->gmax <= s_.feasibility;
    result_.kept_iteration = best->iteration;
    result_.kept_phase = best->phase;
    result_.kept_worst = worst(best->g);
    const std::string where =
        result_.kept_worst >= 0 ? describe(result_.kept_worst, best->g) : "no constraints";
    if (result_.feasible) {
      result_.kept_reason = fmt::format(
          "the lowest J of the {} points evaluated within the feasibility tolerance; "
          "largest constraint {}",
          feasible_points(), where);
    } else {
      result_.kept_reason = fmt::format(
          "no point within the feasibility tolerance: the reported design, the least infeasible of "
          "the {} points evaluated, violates {}",
          points_.size(), where);
    }
    result_.status = result_.feasible ? status : Status::infeasible;
    return result_;
  }

  // The last finite objective value seen (0 before any).
  double reference_value() const { return last_f_; }
  const Problem& problem() const { return p_; }
  const Settings& settings() const { return s_; }
  std::exception_ptr error;
  bool iteration_limit = false;

 private:
  struct Entry {
    Eigen::VectorXd x;
    Evaluation e;
  };
  // Every point evaluated with values, in order, and its log line (−1: none).
  struct Point {
    Eigen::VectorXd x;
    double f = 0.0, gmax = 0.0;
    Eigen::VectorXd g;
    int iteration = -1;
    std::string phase;
  };
  static constexpr std::size_t kCache = 16;

  void fill(Entry& c, bool gradients) {
    Evaluation e = p_.evaluate(c.x, gradients);
    const int n = static_cast<int>(p_.x0.size()), m = p_.constraints;
    if (e.ok && (!std::isfinite(e.f) || e.g.size() != m || !e.g.allFinite()))
      e.ok = false, e.failure = e.failure.empty() ? "non-finite or missing function values" : e.failure;
    if (e.ok && gradients &&
        (e.df.size() != n || e.dg.rows() != m || e.dg.cols() != n || !e.df.allFinite() || !e.dg.allFinite()))
      e.ok = false, e.failure = "non-finite or missing gradients";
    e.has_gradients = e.ok && gradients;
    if (!e.ok) {
      ++result_.failed_evaluations;
      message(fmt::format("evaluation failed ({}); the optimizer backs off", e.failure));
    } else {
      if (gradients) ++result_.gradient_evaluations;
      last_f_ = e.f;
      if (std::none_of(points_.begin(), points_.end(), [&](const Point& p) { return p.x == c.x; }))
        points_.push_back({c.x, e.f, max_constraint(e.g), e.g, -1, ""});
    }
    c.e = std::move(e);
  }

  bool within(const Point& p) const { return p.gmax <= s_.feasibility; }
  int feasible_points() const {
    return static_cast<int>(
        std::count_if(points_.begin(), points_.end(), [&](const Point& p) { return within(p); }));
  }
  // The lowest f within the tolerance (the first of equals), else the least infeasible point.
  const Point* kept() const {
    const Point* best = nullptr;
    for (const Point& p : points_) {
      if (best == nullptr) {
        best = &p;
        continue;
      }
      const bool pw = within(p), bw = within(*best);
      if ((pw && (!bw || p.f < best->f)) || (!pw && !bw && p.gmax < best->gmax)) best = &p;
    }
    return best;
  }
  static int worst(const Eigen::VectorXd& g) {
    if (g.size() == 0) return -1;
    Eigen::Index i = 0;
    g.maxCoeff(&i);
    return static_cast<int>(i);
  }
  std::string describe(int i, const Eigen::VectorXd& g) const {
    return s_.describe_constraint ? s_.describe_constraint(i, g[i]) : fmt::format("g[{}] = {:.3e}", i, g[i]);
  }

  // The final restoration: the last iterate, then the lowest-f point, if within restoration_limit of
  // feasibility but not within the tolerance and below every point within it.
  void restore() {
    if (p_.constraints == 0 || s_.restoration_steps < 1) return;
    std::vector<Eigen::VectorXd> tried;
    for (int pass = 0; pass < 2; ++pass) {
      const Point* k = kept();
      const double f_best = k && within(*k) ? k->f : std::numeric_limits<double>::infinity();
      const Point* candidate = nullptr;
      for (const Point& p : points_) {
        if (within(p) || p.gmax > s_.restoration_limit || !(p.f < f_best)) continue;
        if (std::any_of(tried.begin(), tried.end(), [&](const Eigen::VectorXd& x) { return x == p.x; }))
          continue;
        if (pass == 0 && last_iterate_.size() > 0 && p.x != last_iterate_) continue;
        if (candidate == nullptr || p.f < candidate->f) candidate = &p;
      }
      if (candidate == nullptr) continue;
      tried.push_back(candidate->x);
      const Eigen::VectorXd x = candidate->x, g = candidate->g;  // points_ grows while restoring
      restore_from(x, candidate->iteration, g);
    }
  }

  // Minimum-norm steps d onto g_V + dg_V d = aim for the constraints V above the aim, the bounds kept
  // (a variable the step would take outside is fixed on its bound and the rest solved again).
  void restore_from(const Eigen::VectorXd& x_start, int iteration, const Eigen::VectorXd& g_start) {
    const std::string from =
        iteration >= 0 ? fmt::format("iteration {}", iteration) : std::string("the lowest-J evaluated point");
    const double aim = -s_.restoration_aim * s_.feasibility;
    Eigen::VectorXd x = x_start;
    std::string outcome;
    for (int k = 0;; ++k) {
      const Evaluation e = at(x, true);
      if (!e.ok) {
        outcome = fmt::format("the point after step {} could not be evaluated ({})", k, e.failure);
        break;
      }
      if (k > 0) iterate(x, e.f, max_constraint(e.g), "restoration"), ++result_.restoration_iterations;
      if (max_constraint(e.g) <= s_.feasibility) {
        outcome = fmt::format("within the tolerance after {} step(s), J/J0 {:.6g}; largest constraint {}", k,
                              e.f, describe(worst(e.g), e.g));
        break;
      }
      if (k >= s_.restoration_steps) {
        outcome = fmt::format("still {} after {} steps", describe(worst(e.g), e.g), k);
        break;
      }
      const Eigen::Index n = x.size();
      std::vector<Eigen::Index> rows;
      for (Eigen::Index i = 0; i < e.g.size(); ++i)
        if (e.g[i] > aim) rows.push_back(i);
      Eigen::MatrixXd A(static_cast<Eigen::Index>(rows.size()), n);
      Eigen::VectorXd r(A.rows());
      for (Eigen::Index q = 0; q < A.rows(); ++q) A.row(q) = e.dg.row(rows[q]), r[q] = e.g[rows[q]] - aim;
      Eigen::VectorXd d = Eigen::VectorXd::Zero(n);
      std::vector<bool> fixed(n, false);
      for (Eigen::Index pass = 0; pass <= n; ++pass) {
        std::vector<Eigen::Index> free;
        Eigen::VectorXd rhs = -r;
        for (Eigen::Index j = 0; j < n; ++j)
          if (fixed[j])
            rhs -= A.col(j) * d[j];
          else
            free.push_back(j);
        if (free.empty()) break;
        Eigen::MatrixXd Af(A.rows(), static_cast<Eigen::Index>(free.size()));
        for (std::size_t j = 0; j < free.size(); ++j) Af.col(static_cast<Eigen::Index>(j)) = A.col(free[j]);
        const Eigen::VectorXd df = Af.completeOrthogonalDecomposition().solve(rhs);
        bool clamped = false;
        for (std::size_t j = 0; j < free.size(); ++j) {
          const Eigen::Index v = free[j];
          d[v] = std::isfinite(df[static_cast<Eigen::Index>(j)]) ? df[static_cast<Eigen::Index>(j)] : 0.0;
          const double to = std::clamp(x[v] + d[v], p_.lower[v], p_.upper[v]);
          if (to != x[v] + d[v]) d[v] = to - x[v], fixed[v] = true, clamped = true;
        }
        if (!clamped) break;
      }
      if (!(d.cwiseAbs().maxCoeff() > 0.0)) {
        outcome = fmt::format("no step within the bounds reduces {} (the constraint gradients vanish there)",
                              describe(worst(e.g), e.g));
        break;
      }
      x = (x + d).cwiseMax(p_.lower).cwiseMin(p_.upper);
    }
    const std::string note = fmt::format("restoration from {} (largest constraint {}): {}", from,
                                         describe(worst(g_start), g_start), outcome);
    result_.restoration.push_back(note);
    message(note);
  }

  const Problem& p_;
  const Settings& s_;
  std::vector<Entry> cache_;
  std::vector<Point> points_;
  Result result_;
  Eigen::VectorXd previous_, last_iterate_;
  double last_f_ = 0.0;
  int iterations_ = 0;
};

// --- NLopt ---------------------------------------------------------------------------------------

struct NloptData {
  Driver* driver;
  nlopt_opt opt;
  bool finite_failure;  // CCSA: a failed point gets large finite values (its conservative update needs them)
};

// The values NLopt sees at a point that could not be evaluated: +∞ for SLSQP (its line search
// shortens the step), a value well above the best one for CCSA (then not conservative: ρ grows and
// the step shrinks).
double failure_value(const NloptData& d) {
  if (!d.finite_failure) return HUGE_VAL;
  const double f = d.driver->reference_value();
  return f + 1e2 * (1.0 + std::abs(f));
}

double nlopt_objective(unsigned n, const double* x, double* grad, void* data) {
  auto* d = static_cast<NloptData*>(data);
  try {
    const Evaluation& e = d->driver->at(x, grad != nullptr);
    if (!e.ok) return failure_value(*d);
    if (grad) {
      for (unsigned j = 0; j < n; ++j) grad[j] = e.df[j];
      if (!d->driver->iterate(Eigen::Map<const Eigen::VectorXd>(x, n), e.f, max_constraint(e.g))) {
        d->driver->iteration_limit = true;
        nlopt_force_stop(d->opt);
      }
    }
    return e.f;
  } catch (...) {
    d->driver->error = std::current_exception();
    nlopt_force_stop(d->opt);
    return HUGE_VAL;
  }
}

void nlopt_constraints(unsigned m, double* result, unsigned n, const double* x, double* grad, void* data) {
  auto* d = static_cast<NloptData*>(data);
  try {
    const Evaluation& e = d->driver->at(x, grad != nullptr);
    for (unsigned i = 0; i < m; ++i) result[i] = e.ok ? e.g[i] : (d->finite_failure ? 1e2 : HUGE_VAL);
    if (grad)
      for (unsigned i = 0; i < m; ++i)
        for (unsigned j = 0; j < n; ++j) grad[i * n + j] = e.ok ? e.dg(i, j) : 0.0;
  } catch (...) {
    d->driver->error = std::current_exception();
    nlopt_force_stop(d->opt);
    for (unsigned i = 0; i < m; ++i) result[i] = HUGE_VAL;
  }
}

Result run_nlopt(Driver& driver) {
  const Problem& p = driver.problem();
  const Settings& s = driver.settings();
  const unsigned n = static_cast<unsigned>(p.x0.size()), m = static_cast<unsigned>(p.constraints);
  nlopt_opt opt = nlopt_create(s.algorithm == Algorithm::slsqp ? NLOPT_LD_SLSQP : NLOPT_LD_CCSAQ, n);
  if (!opt) throw std::runtime_error("optimizer: NLopt could not be created");
  NloptData data{&driver, opt, s.algorithm == Algorithm::ccsaq};
  nlopt_set_lower_bounds(opt, p.lower.data());
  nlopt_set_upper_bounds(opt, p.upper.data());
  nlopt_set_min_objective(opt, nlopt_objective, &data);
  const std::vector<double> tol(m, 0.0);
  if (m > 0) nlopt_add_inequality_mconstraint(opt, m, nlopt_constraints, &data, tol.data());
  nlopt_set_ftol_rel(opt, s.ftol_rel);
  nlopt_set_ftol_abs(opt, s.ftol_abs);
  // A bound on the analyses as well (NLopt counts line-search points): generous, the iteration
  // limit is the one that acts.
  nlopt_set_maxeval(opt, 20 * (s.max_iterations + 1));
  Eigen::VectorXd x = p.x0;
  double fmin = 0.0;
  const nlopt_result r = nlopt_optimize(opt, x.data(), &fmin);
  nlopt_destroy(opt);
  if (driver.error) std::rethrow_exception(driver.error);
  switch (r) {
    case NLOPT_SUCCESS:
    case NLOPT_STOPVAL_REACHED:
      return driver.finish(Status::converged, "NLopt: success");
    case NLOPT_FTOL_REACHED:
      return driver.finish(Status::converged, "NLopt: relative or absolute change of J below the tolerance");
    case NLOPT_XTOL_REACHED:
      return driver.finish(Status::converged, "NLopt: change of x below the tolerance");
    case NLOPT_ROUNDOFF_LIMITED:
      return driver.finish(Status::converged, "NLopt: round-off limited (the best point is kept)");
    case NLOPT_MAXEVAL_REACHED:
      return driver.finish(Status::iteration_limit, "NLopt: evaluation limit");
    case NLOPT_FORCED_STOP:
      if (driver.iteration_limit) return driver.finish(Status::iteration_limit, "iteration limit");
      return driver.finish(Status::failed, "NLopt: forced stop");
    default:
      return driver.finish(Status::failed, fmt::format("NLopt: failure ({})", nlopt_result_to_string(r)));
  }
}

// --- IPOPT (a module opened at run time: ipopt_plugin.hpp) ------------------------------------

// The IPOPT module, opened once (never closed): ROTOROPT_IPOPT_PLUGIN, or librotoropt_ipopt.so in the
// build folder, seen from the object holding this code (the program, the test program: that folder or
// its parent; the Python package's core: build/python/rotoropt), or where `cmake --install` puts it,
// PREFIX/lib/rotoropt, seen from the installed program (PREFIX/bin) or the installed Python package
// (PREFIX/lib/python3/dist-packages/rotoropt). InputError if it cannot be opened: the optimizer asked
// for is not available.
ipopt_plugin::EntryPoint ipopt_entry_point() {
  static const std::pair<ipopt_plugin::EntryPoint, std::string> loaded = [] {
    std::vector<std::string> candidates;
    if (const char* env = std::getenv("ROTOROPT_IPOPT_PLUGIN"); env && *env) {
      candidates.emplace_back(env);
    } else {
      Dl_info info{};
      if (dladdr(reinterpret_cast<void*>(&ipopt_entry_point), &info) && info.dli_fname) {
        const std::filesystem::path self = std::filesystem::absolute(info.dli_fname).parent_path();
        candidates.push_back((self / ipopt_plugin::kFileName).string());
        candidates.push_back((self.parent_path() / ipopt_plugin::kFileName).string());
        candidates.push_back(
            (self / "../lib/rotoropt" / ipopt_plugin::kFileName).lexically_normal().string());
        if (self.filename() == "rotoropt") {  // the Python package's folder, built or installed
          candidates.push_back((self / "../.." / ipopt_plugin::kFileName).lexically_normal().string());
          candidates.push_back(
              (self / "../../../rotoropt" / ipopt_plugin::kFileName).lexically_normal().string());
        }
      }
    }
    std::string tried;
    for (const std::string& path : candidates) {
      if (void* handle = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL)) {
        if (void* f = dlsym(handle, ipopt_plugin::kEntryPoint))
          return std::pair{reinterpret_cast<ipopt_plugin::EntryPoint>(f), std::string()};
        tried += fmt::format("{}{}: no {}", tried.empty() ? "" : "; ", path, ipopt_plugin::kEntryPoint);
      } else {
        const char* e = dlerror();
        tried += fmt::format("{}{}", tried.empty() ? "" : "; ", e ? e : path);
      }
    }
    return std::pair{ipopt_plugin::EntryPoint{nullptr},
                     tried.empty() ? std::string("no folder to search") : tried};
  }();
  if (!loaded.first)
    throw InputError(fmt::format("optimizer ipopt: {} cannot be opened ({}); set ROTOROPT_IPOPT_PLUGIN",
                                 ipopt_plugin::kFileName, loaded.second));
  return loaded.first;
}

// The driver as the IPOPT module sees it.
using OptimizerDriver = Driver;
class IpoptDriver final : public ipopt_plugin::Driver {
 public:
  explicit IpoptDriver(OptimizerDriver& d) : d_(d) {}
  const Problem& problem() const override { return d_.problem(); }
  const Settings& settings() const override { return d_.settings(); }
  const Evaluation& at(const double* x, bool gradients) override { return d_.at(x, gradients); }
  const Evaluation& at(const Eigen::VectorXd& x, bool gradients) override { return d_.at(x, gradients); }
  bool iterate(const Eigen::VectorXd& x, double f, double gmax) override { return d_.iterate(x, f, gmax); }
  void set_error(std::exception_ptr e) override { d_.error = std::move(e); }
  bool has_error() const override { return static_cast<bool>(d_.error); }

 private:
  OptimizerDriver& d_;
};

Result run_ipopt(Driver& driver) {
  const ipopt_plugin::EntryPoint run_module = ipopt_entry_point();
  IpoptDriver view(driver);
  ipopt_plugin::Run r;
  run_module(view, ipopt_plugin::kInterfaceVersion, &r);
  if (driver.error) std::rethrow_exception(driver.error);
  switch (r.outcome) {
    case ipopt_plugin::Outcome::optimal:
      return driver.finish(Status::converged, "IPOPT: optimal solution found");
    case ipopt_plugin::Outcome::acceptable:
      return driver.finish(Status::converged, "IPOPT: solved to acceptable level");
    case ipopt_plugin::Outcome::iteration_limit:
      return driver.finish(Status::iteration_limit, "iteration limit");
    case ipopt_plugin::Outcome::infeasible:
      return driver.finish(Status::infeasible, "IPOPT: infeasible problem detected");
    case ipopt_plugin::Outcome::not_initialized:
      throw std::runtime_error("optimizer: IPOPT did not initialize");
    case ipopt_plugin::Outcome::other:
      break;
  }
  return driver.finish(Status::failed, fmt::format("IPOPT: status {}", r.ipopt_status));
}

}  // namespace

void require_available(Algorithm a) {
  if (a == Algorithm::ipopt) ipopt_entry_point();
}

Result minimize(const Problem& p, const Settings& s) {
  const Eigen::Index n = p.x0.size();
  if (n == 0 || p.lower.size() != n || p.upper.size() != n || p.constraints < 0 || !p.evaluate ||
      !p.x0.allFinite())
    throw std::invalid_argument("optimizer: inconsistent problem sizes");
  for (Eigen::Index j = 0; j < n; ++j)
    if (!(p.lower[j] <= p.upper[j]) || !(p.x0[j] >= p.lower[j] && p.x0[j] <= p.upper[j]))
      throw std::invalid_argument(fmt::format("optimizer: variable {} starts outside its bounds", j));
  if (s.max_iterations < 1) throw std::invalid_argument("optimizer: max_iterations must be at least 1");
  Driver driver(p, s);
  return s.algorithm == Algorithm::ipopt ? run_ipopt(driver) : run_nlopt(driver);
}

}  // namespace rotoropt::optimize
