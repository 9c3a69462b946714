// One-line contracts in the spirit of Drake's DRAKE_DEMAND: a precondition whose failure is a bug in
// rotoropt (not bad input, which is InputError) throws a ContractError naming the file, the line, the
// condition and the message. Always on, in every build type.
//
//   ROTOROPT_DEMAND(steps >= 1);
//   ROTOROPT_DEMAND_MSG(a.size() == b.size(), "{} values for {} nodes", a.size(), b.size());
#pragma once

#include <fmt/format.h>

#include <string>
#include <string_view>

#include "rotoropt/core/errors.hpp"

namespace rotoropt::detail {

// The path from src/ on (the build's absolute path says nothing).
constexpr std::string_view contract_file(std::string_view file) {
  const auto at = file.rfind("src/rotoropt/");
  return at == std::string_view::npos ? file : file.substr(at);
}

[[noreturn]] inline void contract_failure(const char* file, int line, const char* condition,
                                          const std::string& message) {
  throw ContractError(fmt::format("internal error (a bug in rotoropt): {}:{}: ROTOROPT_DEMAND({}) failed{}{}",
                                  contract_file(file), line, condition, message.empty() ? "" : ": ",
                                  message));
}

}  // namespace rotoropt::detail

#define ROTOROPT_DEMAND(condition)                                                         \
  do {                                                                                     \
    if (!(condition)) [[unlikely]]                                                         \
      ::rotoropt::detail::contract_failure(__FILE__, __LINE__, #condition, std::string{}); \
  } while (false)

#define ROTOROPT_DEMAND_MSG(condition, ...)                                                             \
  do {                                                                                                  \
    if (!(condition)) [[unlikely]]                                                                      \
      ::rotoropt::detail::contract_failure(__FILE__, __LINE__, #condition, ::fmt::format(__VA_ARGS__)); \
  } while (false)
