// Error types with the exit status the command-line program maps them to.
#pragma once

#include <stdexcept>
#include <string>

namespace rotoropt {

// Bad input: one line naming the file, the key (and line) and the problem. Exit status 2.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A non-converging analysis: names the residual that failed and by how much. Exit status 3.
class ConvergenceError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A broken precondition inside rotoropt (ROTOROPT_DEMAND, core/contract.hpp): a bug in rotoropt,
// never bad input. Exit status 1.
class ContractError : public std::logic_error {
 public:
  using std::logic_error::logic_error;
};

}  // namespace rotoropt
