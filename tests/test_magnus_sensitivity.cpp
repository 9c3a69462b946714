// Derivatives of the Magnus transition matrix and of the Floquet roots (Eq. 10-12) against central
// differences of the same discrete computation, on a periodic three-degree-of-freedom system, and the
// propagation against the stability stage's own transition matrix.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <Eigen/Eigenvalues>
#include <cmath>
#include <complex>
#include <numbers>
#include <unsupported/Eigen/MatrixFunctions>

#include "rotoropt/pipeline/analysis.hpp"
#include "rotoropt/sensitivity/magnus_sensitivity.hpp"
#include "rotoropt/stability/floquet.hpp"
#include "rotoropt/stability/magnus.hpp"
#include "test_support.hpp"

using namespace rotoropt;
using stability::MagnusPropagation;

namespace {

constexpr int kDof = 3;
constexpr int kParams = 4;
using Params = Eigen::Matrix<double, kParams, 1>;

// M, C, K of a damped three-mode system with 1/rev and 2/rev periodic coupling; their derivatives
// with respect to p follow by hand (each entry is linear or quadratic in one parameter).
struct Coefficients {
  Eigen::MatrixXd M, C, K;
};

Coefficients coefficients(const Params& p, double psi) {
  Eigen::MatrixXd M = Eigen::MatrixXd::Identity(kDof, kDof);
  M(0, 0) += p[0] * p[0];
  M(0, 1) = M(1, 0) = 0.1 * std::cos(psi);
  Eigen::MatrixXd C(kDof, kDof);
  C << 0.05 + p[1], 0.3 * std::sin(psi), 0.0, -0.3 * std::sin(psi), 0.04, 0.02 * p[2], 0.0, 0.01, 0.2;
  Eigen::MatrixXd K(kDof, kDof);
  K << 0.49 + p[2] * std::cos(psi), 0.1, 0.0, 0.1, 1.3 + 0.2 * std::sin(2 * psi), p[3] * std::cos(psi), 0.0,
      0.05, 18.0 + p[3];
  return {M, C, K};
}

Coefficients coefficient_derivatives(const Params& p, double psi, int i) {
  Coefficients d{Eigen::MatrixXd::Zero(kDof, kDof), Eigen::MatrixXd::Zero(kDof, kDof),
                 Eigen::MatrixXd::Zero(kDof, kDof)};
  if (i == 0) d.M(0, 0) = 2 * p[0];
  if (i == 1) d.C(0, 0) = 1.0;
  if (i == 2) d.C(1, 2) = 0.02, d.K(0, 0) = std::cos(psi);
  if (i == 3) d.K(1, 2) = std::cos(psi), d.K(2, 2) = 1.0;
  return d;
}

Eigen::MatrixXd state_matrix(const Coefficients& c) {
  const Eigen::PartialPivLU<Eigen::MatrixXd> lu(c.M);
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(2 * kDof, 2 * kDof);
  A.topRightCorner(kDof, kDof).setIdentity();
  A.bottomLeftCorner(kDof, kDof) = -lu.solve(c.K);
  A.bottomRightCorner(kDof, kDof) = -lu.solve(c.C);
  return A;
}

MagnusPropagation propagate(const Params& p, int steps) {
  return stability::magnus_propagate([&](double psi) { return state_matrix(coefficients(p, psi)); }, steps);
}

std::vector<std::array<Eigen::MatrixXd, 2>> state_derivatives(const Params& p, const MagnusPropagation& prop,
                                                              int i) {
  const auto c = stability::magnus_gauss_points();
  std::vector<std::array<Eigen::MatrixXd, 2>> dA;
  for (std::size_t j = 0; j < prop.steps.size(); ++j) {
    std::array<Eigen::MatrixXd, 2> pair;
    for (int g = 0; g < 2; ++g) {
      const double psi = (j + c[g]) * prop.h;
      const Coefficients cf = coefficients(p, psi), d = coefficient_derivatives(p, psi, i);
      pair[g] = sensitivity::state_matrix_derivative(cf.M, g == 0 ? prop.steps[j].A1 : prop.steps[j].A2, d.M,
                                                     d.C, d.K);
    }
    dA.push_back(pair);
  }
  return dA;
}

Params base_params() {
  Params p;
  p << 0.3, 0.02, 0.15, 0.4;
  return p;
}

}  // namespace

TEST(MagnusSensitivity, ExpFrechetMatchesCentralDifferences) {
  Eigen::MatrixXd Omega(4, 4), E(4, 4);
  Omega << 0.1, 0.7, -0.2, 0.0, -0.9, -0.05, 0.3, 0.1, 0.2, 0.0, -0.1, 1.4, 0.0, -0.4, -1.6, 0.02;
  E << 0.3, -0.1, 0.0, 0.2, 0.5, 0.1, -0.7, 0.0, 0.0, 0.4, 0.2, -0.3, 0.1, 0.0, 0.6, -0.2;
  const auto ef = sensitivity::exp_frechet(Omega, E);
  const double t = 1e-4;
  const Eigen::MatrixXd fd =
      (Eigen::MatrixXd((Omega + t * E).exp()) - Eigen::MatrixXd((Omega - t * E).exp())) / (2 * t);
  EXPECT_LT((ef.frechet - fd).norm(), 1e-7 * fd.norm());
  EXPECT_LT((ef.exp - Eigen::MatrixXd(Omega.exp())).norm(), 1e-13 * ef.exp.norm());
}

TEST(MagnusSensitivity, StateMatrixDerivativeMatchesCentralDifferences) {
  const Params p = base_params();
  const double psi = 0.7, t = 1e-6;
  for (int i = 0; i < kParams; ++i) {
    const Coefficients c = coefficients(p, psi), d = coefficient_derivatives(p, psi, i);
    const Eigen::MatrixXd dA = sensitivity::state_matrix_derivative(c.M, state_matrix(c), d.M, d.C, d.K);
    Params pp = p, pm = p;
    pp[i] += t, pm[i] -= t;
    const Eigen::MatrixXd fd =
        (state_matrix(coefficients(pp, psi)) - state_matrix(coefficients(pm, psi))) / (2 * t);
    EXPECT_LT((dA - fd).norm(), 1e-8 * std::max(1.0, fd.norm())) << "parameter " << i;
  }
}

TEST(MagnusSensitivity, TransitionDerivativeMatchesCentralDifferences) {
  const Params p = base_params();
  const int steps = 24;
  const MagnusPropagation prop = propagate(p, steps);
  const double t = 1e-5;
  for (int i = 0; i < kParams; ++i) {
    const Eigen::MatrixXd dPhi = sensitivity::transition_derivative(prop, state_derivatives(p, prop, i));
    Params pp = p, pm = p;
    pp[i] += t, pm[i] -= t;
    const Eigen::MatrixXd fd = (propagate(pp, steps).transition - propagate(pm, steps).transition) / (2 * t);
    EXPECT_LT((dPhi - fd).norm(), 1e-7 * fd.norm()) << "parameter " << i;
  }
}

// Eq. (10)-(12): every root's dα from the forward/backward sweep against central differences of α.
TEST(MagnusSensitivity, RootDerivativesMatchCentralDifferences) {
  const Params p = base_params();
  const int steps = 24;
  auto multipliers = [&](const Params& q) {
    return Eigen::EigenSolver<Eigen::MatrixXd>(propagate(q, steps).transition).eigenvalues();
  };
  const MagnusPropagation prop = propagate(p, steps);
  const Eigen::EigenSolver<Eigen::MatrixXd> es(prop.transition);
  const Eigen::VectorXcd lambda = es.eigenvalues();
  const Eigen::MatrixXcd X = es.eigenvectors(), Y = X.inverse().transpose();
  const double t = 1e-6;
  for (int k = 0; k < lambda.size(); ++k) {
    for (int j = 0; j < lambda.size(); ++j)  // simple multipliers only (Eq. 10 needs them)
      if (j != k) {
        ASSERT_GT(std::abs(lambda[j] - lambda[k]), 1e-3);
      }
    const auto sweep = sensitivity::multiplier_sweep(prop, X.col(k), Y.col(k));
    for (int i = 0; i < kParams; ++i) {
      const std::complex<double> dl =
          sensitivity::multiplier_derivative(prop, sweep, state_derivatives(p, prop, i));
      const double dalpha = sensitivity::root_real_part_derivative(lambda[k], dl);
      Params pp = p, pm = p;
      pp[i] += t, pm[i] -= t;
      auto nearest = [&](const Eigen::VectorXcd& l) {
        int best = 0;
        for (int j = 1; j < l.size(); ++j)
          if (std::abs(l[j] - lambda[k]) < std::abs(l[best] - lambda[k])) best = j;
        return l[best];
      };
      const std::complex<double> lp = nearest(multipliers(pp)), lm = nearest(multipliers(pm));
      const std::complex<double> dl_fd = (lp - lm) / (2 * t);
      const double dalpha_fd =
          (std::log(std::abs(lp)) - std::log(std::abs(lm))) / (2 * std::numbers::pi) / (2 * t);
      EXPECT_LT(std::abs(dl - dl_fd), 1e-6 * std::max(1.0, std::abs(dl_fd)))
          << "root " << k << " parameter " << i;
      EXPECT_NEAR(dalpha, dalpha_fd, 1e-6 * std::max(1e-2, std::abs(dalpha_fd)))
          << "root " << k << " parameter " << i;
    }
  }
}

// The stability stage keeps its Magnus steps (stability/magnus.hpp), and they are the fourth-order
// Magnus method on the interpolated samples written out here independently (Gauss points ½ ∓ √3/6, the
// commutator term, exp):
// each step's A₁, A₂, Ω, E and the kept Φ = E_N ⋯ E_1 are the FloquetResult's transition matrix, so
// the derivative of the kept steps is that of the Φ whose eigenvalues are the roots.
TEST(MagnusSensitivity, FloquetResultKeepsTheMagnusStepsOfItsTransitionMatrix) {
  const auto c = input::read_case(test::source_path("cases/boxbeam.toml"));
  const pipeline::Analysis a = pipeline::run(c, {true, false});
  const stability::PerturbationModel pm(*a.blade, a.mesh, a.structure.modes, *a.response, 6);
  const int steps = 32;
  const stability::FloquetResult f = stability::floquet_stability(pm, {6, steps});
  const MagnusPropagation& prop = f.propagation;
  ASSERT_EQ(static_cast<int>(prop.steps.size()), steps);
  const double h = 2 * std::numbers::pi / steps, r3 = std::sqrt(3.0);
  EXPECT_DOUBLE_EQ(prop.h, h);
  // A at a Magnus point: M, C, K at the 24 samples 2π i / 24, interpolated by the periodic sinc
  // sin(12 t) / (24 tan(t / 2)), then the state form; within 1e-5 of the exact A there (about 2e-6: the
  // base state's 12–16/rev content aliases; over a revolution it moves the roots by 1e-9).
  constexpr int N = 24;
  std::vector<stability::PerturbationMatrices> smp;
  for (int i = 0; i < N; ++i) smp.push_back(pm.at(2 * std::numbers::pi * i / N));
  const auto A_at = [&](double psi) {
    stability::PerturbationMatrices x{Eigen::MatrixXd::Zero(6, 6), Eigen::MatrixXd::Zero(6, 6),
                                      Eigen::MatrixXd::Zero(6, 6)};
    for (int i = 0; i < N; ++i) {
      const double t = psi - 2 * std::numbers::pi * i / N, w = std::sin(N * t / 2) / (N * std::tan(t / 2));
      x.M += w * smp[i].M, x.C += w * smp[i].C, x.K += w * smp[i].K;
    }
    Eigen::MatrixXd A = Eigen::MatrixXd::Zero(12, 12);
    A.topRightCorner(6, 6).setIdentity();
    A.bottomLeftCorner(6, 6) = -x.M.lu().solve(x.K);
    A.bottomRightCorner(6, 6) = -x.M.lu().solve(x.C);
    EXPECT_LT((A - pm.state_matrix(psi)).norm(), 1e-5 * A.norm()) << "psi " << psi;
    return A;
  };
  Eigen::MatrixXd Phi = Eigen::MatrixXd::Identity(12, 12);
  for (int j = 0; j < steps; ++j) {
    const Eigen::MatrixXd A1 = A_at((j + 0.5 - r3 / 6) * h), A2 = A_at((j + 0.5 + r3 / 6) * h);
    const Eigen::MatrixXd Omega = h / 2 * (A1 + A2) + r3 / 12 * h * h * (A2 * A1 - A1 * A2);
    const Eigen::MatrixXd E = Omega.exp();
    const stability::MagnusStep& s = prop.steps[j];
    EXPECT_LT((s.A1 - A1).norm(), 1e-12 * A1.norm()) << "step " << j;
    EXPECT_LT((s.A2 - A2).norm(), 1e-12 * A2.norm()) << "step " << j;
    EXPECT_LT((s.Omega - Omega).norm(), 1e-12 * Omega.norm()) << "step " << j;
    EXPECT_LT((s.E - E).norm(), 1e-12 * E.norm()) << "step " << j;
    Phi = E * Phi;
  }
  EXPECT_LT((prop.transition - Phi).norm(), 1e-11 * Phi.norm());
  EXPECT_EQ((f.transition - prop.transition).norm(), 0.0);
}
