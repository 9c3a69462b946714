// The batched Fréchet derivative of the exponential (ExpFrechetPade: scaling and squaring with the
// Padé approximant's derivative, Al-Mohy & Higham 2009, Algorithm 6.4) against the block form
// exp([Ω E; 0 Ω]) = [exp Ω  L_exp(Ω, E); 0  exp Ω] (exp_frechet, Eigen's exponential of the 2n block),
// on random matrices over every Padé degree and several scalings, and on the box beam's Magnus Ω.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <random>
#include <set>
#include <unsupported/Eigen/MatrixFunctions>

#include "rotoropt/pipeline/analysis.hpp"
#include "rotoropt/sensitivity/magnus_sensitivity.hpp"
#include "rotoropt/stability/floquet.hpp"
#include "test_support.hpp"

using namespace rotoropt;

namespace {

double relative(const Eigen::MatrixXd& a, const Eigen::MatrixXd& ref) {
  return (a - ref).norm() / ref.norm();
}

Eigen::MatrixXd random_matrix(std::mt19937& rng, int n, double one_norm) {
  std::normal_distribution<double> d(0.0, 1.0);
  Eigen::MatrixXd X(n, n);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) X(i, j) = d(rng);
  return X * (one_norm / X.cwiseAbs().colwise().sum().maxCoeff());
}

// Every direction's L_exp and exp(Ω) against the block exponential.
void expect_matches_block(const Eigen::MatrixXd& Omega, const std::vector<Eigen::MatrixXd>& E, double tol,
                          const std::string& what) {
  sensitivity::ExpFrechetPade f(Omega);
  const std::vector<Eigen::MatrixXd> L = sensitivity::exp_frechet_many(Omega, E);
  ASSERT_EQ(L.size(), E.size());
  for (std::size_t i = 0; i < E.size(); ++i) {
    const sensitivity::ExpFrechet ref = sensitivity::exp_frechet(Omega, E[i]);
    EXPECT_LT(relative(L[i], ref.frechet), tol) << what << " direction " << i;
    EXPECT_LT(relative(f.frechet(E[i]), ref.frechet), tol) << what << " direction " << i << " (class)";
  }
  EXPECT_LT(relative(f.exp(), Eigen::MatrixXd(Omega.exp())), tol) << what << " exp";
}

}  // namespace

TEST(ExpFrechet, BatchedMatchesBlockOverDegreesAndScalings) {
  std::mt19937 rng(20260);
  std::set<int> degrees, squarings;
  const double norms[] = {1e-3, 1e-2, 0.1, 0.5, 1.5, 3.0, 10.0, 40.0};
  const int sizes[] = {3, 8, 21, 51, 60};
  for (const int n : sizes)
    for (const double nrm : norms) {
      const Eigen::MatrixXd Omega = random_matrix(rng, n, nrm);
      const int k = 1 + static_cast<int>(degrees.size() + squarings.size() + n) % 5;
      std::vector<Eigen::MatrixXd> E;
      for (int i = 0; i < k; ++i) E.push_back(random_matrix(rng, n, std::pow(10.0, i - 2.0)));
      const sensitivity::ExpFrechetPade f(Omega);
      degrees.insert(f.degree());
      squarings.insert(f.squarings());
      expect_matches_block(Omega, E, 1e-13, "n " + std::to_string(n) + " norm " + std::to_string(nrm));
    }
  EXPECT_EQ(degrees, (std::set<int>{3, 5, 7, 9, 13}));
  EXPECT_TRUE(squarings.count(0) && squarings.count(1) && squarings.count(3));
}

TEST(ExpFrechet, EveryDirectionCountFromOneToFive) {
  std::mt19937 rng(7);
  for (int k = 1; k <= 5; ++k) {
    const Eigen::MatrixXd Omega = random_matrix(rng, 12, 2.5 * k);
    std::vector<Eigen::MatrixXd> E;
    for (int i = 0; i < k; ++i) E.push_back(random_matrix(rng, 12, 1.0));
    expect_matches_block(Omega, E, 1e-13, "k " + std::to_string(k));
  }
}

// Linear in E: L(Ω, a E₁ + b E₂) = a L(Ω, E₁) + b L(Ω, E₂); zero for E = 0; exp(0) = I.
TEST(ExpFrechet, LinearInTheDirection) {
  std::mt19937 rng(11);
  const Eigen::MatrixXd Omega = random_matrix(rng, 9, 4.0), E1 = random_matrix(rng, 9, 1.0),
                        E2 = random_matrix(rng, 9, 3.0);
  sensitivity::ExpFrechetPade f(Omega);
  const Eigen::MatrixXd L = f.frechet(0.3 * E1 - 2.0 * E2);
  EXPECT_LT(relative(L, Eigen::MatrixXd(0.3 * f.frechet(E1) - 2.0 * f.frechet(E2))), 1e-14);
  EXPECT_EQ(f.frechet(Eigen::MatrixXd::Zero(9, 9)).norm(), 0.0);
  sensitivity::ExpFrechetPade zero(Eigen::MatrixXd::Zero(4, 4));
  EXPECT_EQ((zero.exp() - Eigen::MatrixXd::Identity(4, 4)).norm(), 0.0);
  EXPECT_LT(relative(zero.frechet(E1.topLeftCorner(4, 4)), E1.topLeftCorner(4, 4)), 1e-15);
}

// The box beam's Magnus steps (their Ω and Ωᵀ, the adjoint's), directions a bᵀ of a root's
// eigenvectors as the adjoint uses them and the steps' dΩ-like A₂ A₁ − A₁ A₂.
TEST(ExpFrechet, BatchedMatchesBlockOnBoxBeamMagnusSteps) {
  const auto c = input::read_case(test::source_path("cases/boxbeam.toml"));
  const pipeline::Analysis a = pipeline::run(c, {true, false});
  const stability::PerturbationModel pm(*a.blade, a.mesh, a.structure.modes, *a.response, 6);
  const stability::FloquetResult f = stability::floquet_stability(pm, {6, 32});
  const auto& prop = f.propagation;
  ASSERT_FALSE(prop.steps.empty());
  for (std::size_t j = 0; j < prop.steps.size(); j += 5) {
    const stability::MagnusStep& s = prop.steps[j];
    std::vector<Eigen::MatrixXd> E;
    for (int r = 0; r < 2; ++r) {
      const Eigen::MatrixXcd ab = f.left.col(r) * f.right.col(r).transpose();
      E.push_back(ab.real());
      E.push_back(ab.imag());
    }
    E.push_back(s.A2 * s.A1 - s.A1 * s.A2);
    expect_matches_block(s.Omega, E, 1e-13, "step " + std::to_string(j));
    expect_matches_block(s.Omega.transpose(), E, 1e-13, "step " + std::to_string(j) + " transposed");
  }
}
