// IPOPT is opened at run time, only when an optimization asks for it: its 23 shared libraries (MUMPS,
// LAPACK, OpenBLAS, SCOTCH, gfortran) would otherwise load with every run of the program (5 ms of a
// 15 ms `rotoropt modes`, docs/performance.md). The adapter lives in the module librotoropt_ipopt.so
// (plugins/ipopt_plugin.cpp), built beside the program; it reaches the optimizer driver only through
// this virtual interface, so it needs no symbol of the program.
#pragma once

#include <Eigen/Core>
#include <exception>

#include "rotoropt/optimize/nlp.hpp"

namespace rotoropt::optimize::ipopt_plugin {

inline constexpr const char* kFileName = "librotoropt_ipopt.so";
inline constexpr const char* kEntryPoint = "rotoropt_run_ipopt";
inline constexpr int kInterfaceVersion = 1;

// What the IPOPT adapter needs of the driver (nlp.cpp).
class Driver {
 public:
  virtual ~Driver() = default;
  virtual const Problem& problem() const = 0;
  virtual const Settings& settings() const = 0;
  // The (cached) evaluation at x, of problem().x0.size() entries.
  virtual const Evaluation& at(const double* x, bool gradients) = 0;
  virtual const Evaluation& at(const Eigen::VectorXd& x, bool gradients) = 0;
  // A new iterate; false once the iteration limit is passed.
  virtual bool iterate(const Eigen::VectorXd& x, double f, double max_constraint) = 0;
  // An exception thrown inside a callback, kept to be rethrown once IPOPT has returned.
  virtual void set_error(std::exception_ptr e) = 0;
  virtual bool has_error() const = 0;
};

// What the run ended with, IPOPT's ApplicationReturnStatus mapped to the driver's terms.
enum class Outcome { optimal, acceptable, iteration_limit, infeasible, other, not_initialized };
struct Run {
  Outcome outcome = Outcome::other;
  int ipopt_status = 0;  // IPOPT's ApplicationReturnStatus
};

// The module's entry point, `extern "C"`: runs IPOPT on the driver's problem and says how it ended in
// *run. `version` must be kInterfaceVersion (else Outcome::not_initialized).
using EntryPoint = void (*)(Driver& driver, int version, Run* run);

}  // namespace rotoropt::optimize::ipopt_plugin
