// librotoropt_ipopt.so: the IPOPT adapter of the optimizer layer, opened at run time by nlp.cpp
// (src/rotoropt/optimize/ipopt_plugin.hpp). Links IPOPT; uses nothing of the program but the driver's
// virtual interface.
#include <IpIpoptApplication.hpp>
#include <IpTNLP.hpp>
#include <exception>

#include "rotoropt/optimize/ipopt_plugin.hpp"

namespace {

using rotoropt::optimize::Evaluation;
using rotoropt::optimize::Problem;
using rotoropt::optimize::Settings;
using Driver = rotoropt::optimize::ipopt_plugin::Driver;
namespace plugin = rotoropt::optimize::ipopt_plugin;

double max_constraint(const Eigen::VectorXd& g) {
  return g.size() > 0 ? g.maxCoeff() : 0.0;
}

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
      return d_.iterate(last_, e.ok ? e.f : obj_value, e.ok ? max_constraint(e.g) : inf_pr) &&
             !d_.has_error();
    }
    return !d_.has_error();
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
      d_.set_error(std::current_exception());
      return false;
    }
  }
  Driver& d_;
  Eigen::VectorXd last_;
};

}  // namespace

extern "C" void rotoropt_run_ipopt(Driver& driver, int version, plugin::Run* out) {
  plugin::Run& run = *out;
  run = {};
  if (version != plugin::kInterfaceVersion) {
    run.outcome = plugin::Outcome::not_initialized;
    return;
  }
  const Settings& s = driver.settings();
  Ipopt::SmartPtr<IpoptAdapter> nlp = new IpoptAdapter(driver);
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
  app->Options()->SetIntegerValue("print_level", 0);
  app->Options()->SetStringValue("sb", "yes");
  app->Options()->SetStringValue("hessian_approximation", "limited-memory");
  app->Options()->SetStringValue("mu_strategy", "adaptive");
  app->Options()->SetIntegerValue("max_iter", s.max_iterations);
  app->Options()->SetNumericValue("tol", 1e-8);
  // Feasible as the other optimizers count it (the driver's tolerance, not IPOPT's default 1e-4);
  // the driver chooses the reported point and restores a near-feasible last one either way.
  app->Options()->SetNumericValue("constr_viol_tol", s.feasibility);
  // The termination of the other optimizers as IPOPT's acceptable level: J changing by less than
  // ftol_rel over three iterations at a point within the feasibility tolerance.
  app->Options()->SetNumericValue("acceptable_tol", 1e-4);
  app->Options()->SetNumericValue("acceptable_obj_change_tol", s.ftol_rel);
  app->Options()->SetNumericValue("acceptable_constr_viol_tol", s.feasibility);
  app->Options()->SetIntegerValue("acceptable_iter", 3);
  if (app->Initialize() != Ipopt::Solve_Succeeded) {
    run.outcome = plugin::Outcome::not_initialized;
    return;
  }
  const Ipopt::ApplicationReturnStatus r = app->OptimizeTNLP(nlp);
  run.ipopt_status = static_cast<int>(r);
  switch (r) {
    case Ipopt::Solve_Succeeded:
      run.outcome = plugin::Outcome::optimal;
      break;
    case Ipopt::Solved_To_Acceptable_Level:
      run.outcome = plugin::Outcome::acceptable;
      break;
    case Ipopt::Maximum_Iterations_Exceeded:
    case Ipopt::User_Requested_Stop:
      run.outcome = plugin::Outcome::iteration_limit;
      break;
    case Ipopt::Infeasible_Problem_Detected:
      run.outcome = plugin::Outcome::infeasible;
      break;
    default:
      run.outcome = plugin::Outcome::other;
  }
}
