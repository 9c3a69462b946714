#include "rotoropt/sensitivity/magnus_sensitivity.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <unsupported/Eigen/MatrixFunctions>

namespace rotoropt::sensitivity {

namespace {
constexpr double kTwoPi = 2.0 * std::numbers::pi;
const double kMagnusCommutator = std::sqrt(3.0) / 12.0;
}  // namespace

Eigen::MatrixXd magnus_exponent_derivative(const Eigen::MatrixXd& A1, const Eigen::MatrixXd& A2,
                                           const Eigen::MatrixXd& dA1, const Eigen::MatrixXd& dA2, double h) {
  return 0.5 * h * (dA1 + dA2) + kMagnusCommutator * h * h * (dA2 * A1 + A2 * dA1 - dA1 * A2 - A1 * dA2);
}

ExpFrechet exp_frechet(const Eigen::MatrixXd& Omega, const Eigen::MatrixXd& direction) {
  const Eigen::Index n = Omega.rows();
  Eigen::MatrixXd block = Eigen::MatrixXd::Zero(2 * n, 2 * n);
  block.topLeftCorner(n, n) = Omega;
  block.bottomRightCorner(n, n) = Omega;
  block.topRightCorner(n, n) = direction;
  const Eigen::MatrixXd e = block.exp();
  return {e.topLeftCorner(n, n), e.topRightCorner(n, n)};
}

Eigen::MatrixXd transition_derivative(const stability::MagnusPropagation& prop,
                                      const std::vector<std::array<Eigen::MatrixXd, 2>>& dA) {
  if (dA.size() != prop.steps.size())
    throw std::invalid_argument("transition_derivative: one dA pair per Magnus step is required");
  // d(E_j ⋯ E_1) = dE_j (E_{j−1} ⋯ E_1) + E_j d(E_{j−1} ⋯ E_1), accumulated with the product.
  const Eigen::Index n = prop.transition.rows();
  Eigen::MatrixXd P = Eigen::MatrixXd::Identity(n, n), dP = Eigen::MatrixXd::Zero(n, n);
  for (std::size_t j = 0; j < prop.steps.size(); ++j) {
    const stability::MagnusStep& s = prop.steps[j];
    const Eigen::MatrixXd dOmega = magnus_exponent_derivative(s.A1, s.A2, dA[j][0], dA[j][1], prop.h);
    const Eigen::MatrixXd dE = exp_frechet(s.Omega, dOmega).frechet;
    dP = dE * P + s.E * dP;
    P = s.E * P;
  }
  return dP;
}

MultiplierSweep multiplier_sweep(const stability::MagnusPropagation& prop, const Eigen::VectorXcd& right,
                                 const Eigen::VectorXcd& left) {
  const std::size_t N = prop.steps.size();
  MultiplierSweep sw;
  sw.forward.resize(N);
  sw.backward.resize(N);
  Eigen::VectorXcd b = right;
  for (std::size_t j = 0; j < N; ++j) {
    sw.forward[j] = b;
    b = prop.steps[j].E * b;
  }
  Eigen::VectorXcd a = left;
  for (std::size_t j = N; j-- > 0;) {
    sw.backward[j] = a;
    a = prop.steps[j].E.transpose() * a;
  }
  return sw;
}

std::complex<double> multiplier_derivative(const stability::MagnusPropagation& prop,
                                           const MultiplierSweep& sweep,
                                           const std::vector<std::array<Eigen::MatrixXd, 2>>& dA) {
  if (dA.size() != prop.steps.size())
    throw std::invalid_argument("multiplier_derivative: one dA pair per Magnus step is required");
  std::complex<double> d = 0.0;
  for (std::size_t j = 0; j < prop.steps.size(); ++j) {
    const stability::MagnusStep& s = prop.steps[j];
    const Eigen::MatrixXd dOmega = magnus_exponent_derivative(s.A1, s.A2, dA[j][0], dA[j][1], prop.h);
    const Eigen::MatrixXd dE = exp_frechet(s.Omega, dOmega).frechet;
    const Eigen::VectorXcd dEb = dE * sweep.forward[j];
    d += sweep.backward[j].cwiseProduct(dEb).sum();  // aᵀ (dE b), unconjugated
  }
  return d;
}

double root_real_part_derivative(std::complex<double> multiplier, std::complex<double> dmultiplier) {
  return (std::conj(multiplier) * dmultiplier).real() / std::norm(multiplier) / kTwoPi;
}

Eigen::MatrixXd state_matrix_derivative(const Eigen::MatrixXd& M, const Eigen::MatrixXd& A,
                                        const Eigen::MatrixXd& dM, const Eigen::MatrixXd& dC,
                                        const Eigen::MatrixXd& dK) {
  const Eigen::Index n = M.rows();
  const Eigen::PartialPivLU<Eigen::MatrixXd> lu(M);
  Eigen::MatrixXd dA = Eigen::MatrixXd::Zero(2 * n, 2 * n);
  dA.bottomLeftCorner(n, n) = -lu.solve(dK + dM * A.bottomLeftCorner(n, n));
  dA.bottomRightCorner(n, n) = -lu.solve(dC + dM * A.bottomRightCorner(n, n));
  return dA;
}

}  // namespace rotoropt::sensitivity
