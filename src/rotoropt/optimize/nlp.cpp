#include "rotoropt/optimize/nlp.hpp"

#include <fmt/format.h>
#include <nlopt.h>
#include <IpIpoptApplication.hpp>
#include <IpTNLP.hpp>

#include <cmath>
#include <exception>
#include <limits>
#include <stdexcept>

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

// The evaluations by design vector, the best point and the iteration log, shared by the adapters.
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
  bool iterate(const Eigen::VectorXd& x, double f, double gmax) {
    Iteration it;
    it.iteration = iterations_;
    it.f = f;
    it.max_constraint = gmax;
    it.step = previous_.size() > 0 ? (x - previous_).cwiseAbs().maxCoeff() : 0.0;
    it.evaluations = result_.evaluations;
    it.x = x;
    for (const Entry& c : cache_)
      if (c.x == x && c.e.ok)
        for (int i = 0; i < c.e.g.size(); ++i)
          if (c.e.g[i] > -s_.active_tolerance) it.active.push_back(i);
    previous_ = x;
    if (s_.on_iteration) s_.on_iteration(it);
    ++iterations_;
    return iterations_ <= s_.max_iterations;
  }

  void message(const std::string& m) const {
    if (s_.on_message) s_.on_message(m);
  }

  Result finish(Status status, std::string message) {
    result_.iterations = std::max(iterations_ - 1, 0);
    result_.message = std::move(message);
    if (best_x_.size() == 0) {
      result_.status = Status::failed;
      result_.x = p_.x0;
      if (result_.message.empty()) result_.message = "no point could be evaluated";
      return result_;
    }
    result_.x = best_x_, result_.f = best_f_, result_.g = best_g_;
    result_.status = feasible_ ? status : Status::infeasible;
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
      const double gmax = max_constraint(e.g);
      const bool feasible = gmax <= s_.feasibility;
      // The best feasible point, else the least infeasible one.
      if ((feasible && (!feasible_ || e.f < best_f_)) || (!feasible && !feasible_ && gmax < best_gmax_)) {
        best_x_ = c.x, best_f_ = e.f, best_g_ = e.g, best_gmax_ = gmax;
        feasible_ = feasible_ || feasible;
      }
    }
    c.e = std::move(e);
  }

  const Problem& p_;
  const Settings& s_;
  std::vector<Entry> cache_;
  Result result_;
  Eigen::VectorXd best_x_, best_g_, previous_;
  double best_f_ = std::numeric_limits<double>::infinity();
  double best_gmax_ = std::numeric_limits<double>::infinity();
  bool feasible_ = false;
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

// --- IPOPT ---------------------------------------------------------------------------------------

constexpr double kIpoptInfinity = 1e19;  // IPOPT's default nlp_upper_bound_inf

class IpoptAdapter : public Ipopt::TNLP {
 public:
  explicit IpoptAdapter(Driver& d) : d_(d) {}
  Ipopt::SolverReturn status = Ipopt::INTERNAL_ERROR;

  bool get_nlp_info(Ipopt::Index& n, Ipopt::Index& m, Ipopt::Index& nnz_jac_g, Ipopt::Index& nnz_h_lag,
                    IndexStyleEnum& index_style) override {
    n = static_cast<Ipopt::Index>(d_.problem().x0.size());
    m = d_.problem().constraints;
    nnz_jac_g = n * m;
    nnz_h_lag = 0;
    index_style = C_STYLE;
    return true;
  }
  bool get_bounds_info(Ipopt::Index n, Ipopt::Number* x_l, Ipopt::Number* x_u, Ipopt::Index m,
                       Ipopt::Number* g_l, Ipopt::Number* g_u) override {
    const Problem& p = d_.problem();
    for (Ipopt::Index j = 0; j < n; ++j) {
      x_l[j] = std::isfinite(p.lower[j]) ? p.lower[j] : -kIpoptInfinity;
      x_u[j] = std::isfinite(p.upper[j]) ? p.upper[j] : kIpoptInfinity;
    }
    for (Ipopt::Index i = 0; i < m; ++i) g_l[i] = -kIpoptInfinity, g_u[i] = 0.0;
    return true;
  }
  bool get_starting_point(Ipopt::Index n, bool, Ipopt::Number* x, bool, Ipopt::Number*, Ipopt::Number*,
                          Ipopt::Index, bool, Ipopt::Number*) override {
    for (Ipopt::Index j = 0; j < n; ++j) x[j] = d_.problem().x0[j];
    return true;
  }
  bool eval_f(Ipopt::Index, const Ipopt::Number* x, bool, Ipopt::Number& f) override {
    return guarded([&] {
      const Evaluation& e = d_.at(x, false);
      if (e.ok) f = e.f, last_ = Eigen::Map<const Eigen::VectorXd>(x, d_.problem().x0.size());
      return e.ok;
    });
  }
  bool eval_grad_f(Ipopt::Index n, const Ipopt::Number* x, bool, Ipopt::Number* grad) override {
    return guarded([&] {
      const Evaluation& e = d_.at(x, true);
      if (e.ok)
        for (Ipopt::Index j = 0; j < n; ++j) grad[j] = e.df[j];
      return e.ok;
    });
  }
  bool eval_g(Ipopt::Index, const Ipopt::Number* x, bool, Ipopt::Index m, Ipopt::Number* g) override {
    return guarded([&] {
      const Evaluation& e = d_.at(x, false);
      if (e.ok)
        for (Ipopt::Index i = 0; i < m; ++i) g[i] = e.g[i];
      return e.ok;
    });
  }
  bool eval_jac_g(Ipopt::Index n, const Ipopt::Number* x, bool, Ipopt::Index m, Ipopt::Index,
                  Ipopt::Index* iRow, Ipopt::Index* jCol, Ipopt::Number* values) override {
    if (!values) {
      for (Ipopt::Index i = 0, k = 0; i < m; ++i)
        for (Ipopt::Index j = 0; j < n; ++j, ++k) iRow[k] = i, jCol[k] = j;
      return true;
    }
    return guarded([&] {
      const Evaluation& e = d_.at(x, true);
      if (e.ok)
        for (Ipopt::Index i = 0, k = 0; i < m; ++i)
          for (Ipopt::Index j = 0; j < n; ++j, ++k) values[k] = e.dg(i, j);
      return e.ok;
    });
  }
  bool intermediate_callback(Ipopt::AlgorithmMode, Ipopt::Index, Ipopt::Number obj_value,
                             Ipopt::Number inf_pr, Ipopt::Number, Ipopt::Number, Ipopt::Number, Ipopt::Number,
                             Ipopt::Number, Ipopt::Number, Ipopt::Index, const Ipopt::IpoptData*,
                             Ipopt::IpoptCalculatedQuantities*) override {
    // The iterate's values: IPOPT evaluates the accepted trial point last.
    if (last_.size() > 0) {
      const Evaluation& e = d_.at(last_, false);
      return d_.iterate(last_, e.ok ? e.f : obj_value, e.ok ? max_constraint(e.g) : inf_pr) && !d_.error;
    }
    return !d_.error;
  }
  void finalize_solution(Ipopt::SolverReturn s, Ipopt::Index, const Ipopt::Number*, const Ipopt::Number*,
                         const Ipopt::Number*, Ipopt::Index, const Ipopt::Number*, const Ipopt::Number*,
                         Ipopt::Number, const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    status = s;
  }

 private:
  template <class F>
  bool guarded(F&& f) {
    try {
      return f();
    } catch (...) {
      d_.error = std::current_exception();
      return false;
    }
  }
  Driver& d_;
  Eigen::VectorXd last_;
};

Result run_ipopt(Driver& driver) {
  const Settings& s = driver.settings();
  Ipopt::SmartPtr<IpoptAdapter> nlp = new IpoptAdapter(driver);
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
  app->Options()->SetIntegerValue("print_level", 0);
  app->Options()->SetStringValue("sb", "yes");
  app->Options()->SetStringValue("hessian_approximation", "limited-memory");
  app->Options()->SetStringValue("mu_strategy", "adaptive");
  app->Options()->SetIntegerValue("max_iter", s.max_iterations);
  app->Options()->SetNumericValue("tol", 1e-8);
  // The termination of the other optimizers as IPOPT's acceptable level: J changing by less than
  // ftol_rel over three iterations at a point within the feasibility tolerance.
  app->Options()->SetNumericValue("acceptable_tol", 1e-4);
  app->Options()->SetNumericValue("acceptable_obj_change_tol", s.ftol_rel);
  app->Options()->SetNumericValue("acceptable_constr_viol_tol", s.feasibility);
  app->Options()->SetIntegerValue("acceptable_iter", 3);
  if (app->Initialize() != Ipopt::Solve_Succeeded)
    throw std::runtime_error("optimizer: IPOPT did not initialize");
  const Ipopt::ApplicationReturnStatus r = app->OptimizeTNLP(nlp);
  if (driver.error) std::rethrow_exception(driver.error);
  switch (r) {
    case Ipopt::Solve_Succeeded:
      return driver.finish(Status::converged, "IPOPT: optimal solution found");
    case Ipopt::Solved_To_Acceptable_Level:
      return driver.finish(Status::converged, "IPOPT: solved to acceptable level");
    case Ipopt::Maximum_Iterations_Exceeded:
    case Ipopt::User_Requested_Stop:
      return driver.finish(Status::iteration_limit, "iteration limit");
    case Ipopt::Infeasible_Problem_Detected:
      return driver.finish(Status::infeasible, "IPOPT: infeasible problem detected");
    default:
      return driver.finish(Status::failed, fmt::format("IPOPT: status {}", static_cast<int>(r)));
  }
}

}  // namespace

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
