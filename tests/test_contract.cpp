// ROTOROPT_DEMAND and ROTOROPT_DEMAND_MSG (core/contract.hpp): a failed precondition throws a
// ContractError (a std::logic_error) naming the file, the line, the condition and the message.
#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

#include "rotoropt/core/contract.hpp"
#include "rotoropt/core/quadrature.hpp"
#include "rotoropt/stability/magnus.hpp"
#include "rotoropt/structure/blade_structure.hpp"
#include "test_support.hpp"

namespace {

constexpr int kDemandLine = __LINE__ + 3;  // the line of the ROTOROPT_DEMAND below

int demand_positive(int n) {
  ROTOROPT_DEMAND(n > 0);
  return n;
}

int demand_with_message(int n, int limit) {
  ROTOROPT_DEMAND_MSG(n <= limit, "{} modes asked for, {} computed", n, limit);
  return n;
}

std::string message_of(auto&& call) {
  try {
    call();
  } catch (const rotoropt::ContractError& e) {
    return e.what();
  }
  return "";
}

TEST(Contract, HoldingConditionPassesThrough) {
  EXPECT_EQ(demand_positive(3), 3);
  EXPECT_EQ(demand_with_message(2, 4), 2);
}

TEST(Contract, FailureNamesFileLineAndCondition) {
  const std::string what = message_of([] { demand_positive(0); });
  EXPECT_NE(what.find("test_contract.cpp:" + std::to_string(kDemandLine)), std::string::npos) << what;
  EXPECT_NE(what.find("ROTOROPT_DEMAND(n > 0) failed"), std::string::npos) << what;
  EXPECT_NE(what.find("a bug in rotoropt"), std::string::npos) << what;
  EXPECT_EQ(what.find('\n'), std::string::npos) << what;  // one line
}

TEST(Contract, MessageIsFormatted) {
  const std::string what = message_of([] { demand_with_message(7, 4); });
  EXPECT_NE(what.find("ROTOROPT_DEMAND(n <= limit) failed: 7 modes asked for, 4 computed"), std::string::npos)
      << what;
}

TEST(Contract, IsALogicErrorNotAnInputError) {
  EXPECT_THROW(demand_positive(-1), std::logic_error);
  try {
    demand_positive(-1);
  } catch (const std::runtime_error&) {
    FAIL() << "a contract failure is not a runtime error (InputError, ConvergenceError)";
  } catch (const std::logic_error&) {
  }
}

TEST(Contract, EvaluatesTheConditionOnce) {
  int calls = 0;
  const auto count = [&] { return ++calls > 0; };
  ROTOROPT_DEMAND(count());
  EXPECT_EQ(calls, 1);
}

TEST(Contract, AppliedToPreconditions) {
  // A Gauss rule of no points, a Magnus propagation of no steps: bugs of the caller.
  EXPECT_THROW(rotoropt::gauss_legendre_01(0), rotoropt::ContractError);
  EXPECT_THROW(rotoropt::stability::magnus_propagate([](double) { return Eigen::MatrixXd::Zero(2, 2); }, 0),
               rotoropt::ContractError);
  // Sections for another blade's elements.
  const auto mesh = rotoropt::structure::make_blade_mesh(rotoropt::test::generic_case(5));
  const std::vector<rotoropt::section::SectionProperties<double>> four(4);
  EXPECT_THROW(rotoropt::structure::assemble_structure<double>(mesh, four), rotoropt::ContractError);
  EXPECT_THROW(rotoropt::structure::autorotation_inertia<double>(mesh, four), rotoropt::ContractError);
}

}  // namespace
