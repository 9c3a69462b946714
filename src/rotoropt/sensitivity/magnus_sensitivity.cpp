#include "rotoropt/sensitivity/magnus_sensitivity.hpp"

#include <Eigen/Dense>
#include <algorithm>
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

namespace {

// Padé coefficients b_0 … b_m of r_m (Higham 2005; Eigen's MatrixExponential.h) and the θ_m below which
// degree m needs no scaling (Al-Mohy & Higham 2009, Table 6.1; θ₁₃ the scaling target).
constexpr double kPade3[] = {120.0, 60.0, 12.0, 1.0};
constexpr double kPade5[] = {30240.0, 15120.0, 3360.0, 420.0, 30.0, 1.0};
constexpr double kPade7[] = {17297280.0, 8648640.0, 1995840.0, 277200.0, 25200.0, 1512.0, 56.0, 1.0};
constexpr double kPade9[] = {17643225600.0, 8821612800.0, 2075673600.0, 302702400.0, 30270240.0,
                             2162160.0,     110880.0,     3960.0,       90.0,        1.0};
constexpr double kPade13[] = {64764752532480000.0,
                              32382376266240000.0,
                              7771770303897600.0,
                              1187353796428800.0,
                              129060195264000.0,
                              10559470521600.0,
                              670442572800.0,
                              33522128640.0,
                              1323241920.0,
                              40840800.0,
                              960960.0,
                              16380.0,
                              182.0,
                              1.0};
constexpr double kTheta[] = {1.495585217958292e-2, 2.539398330063230e-1, 9.504178996162932e-1,
                             2.097847961257068};
constexpr double kTheta13 = 5.371920351148152;
constexpr int kMaxSquarings = 1100;  // ‖Ω‖₁ ≤ DBL_MAX needs at most 1024

const double* pade_coefficients(int m) {
  switch (m) {
    case 3:
      return kPade3;
    case 5:
      return kPade5;
    case 7:
      return kPade7;
    case 9:
      return kPade9;
    default:
      return kPade13;
  }
}

}  // namespace

ExpFrechetPade::ExpFrechetPade(const Eigen::MatrixXd& Omega) {
  const Eigen::Index n = Omega.rows();
  if (Omega.cols() != n) throw std::invalid_argument("ExpFrechetPade: Ω must be square");
  const double norm = n == 0 ? 0.0 : Omega.cwiseAbs().colwise().sum().maxCoeff();
  int s = 0;
  degree_ = 13;
  for (int i = 0; i < 4; ++i)
    if (norm < kTheta[i]) {
      degree_ = 3 + 2 * i;
      break;
    }
  if (degree_ == 13 && std::isfinite(norm)) {
    std::frexp(norm / kTheta13, &s);  // s = ⌈log₂(‖Ω‖₁/θ₁₃)⌉ as Eigen's exp
    s = std::clamp(s, 0, kMaxSquarings);
  }
  scale_ = std::ldexp(1.0, -s);
  A_ = scale_ * Omega;
  const double* b = pade_coefficients(degree_);
  const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(n, n);
  const int powers = degree_ == 13 ? 3 : (degree_ - 1) / 2;
  pow_.resize(powers);
  pow_[0].noalias() = A_ * A_;
  for (int k = 1; k < powers; ++k) pow_[k].noalias() = pow_[k - 1] * pow_[0];  // A^{2k+2} = A^{2k} A²
  Eigen::MatrixXd V;
  if (degree_ < 13) {
    // U = A Σ b_{2k+1} A^{2k}, V = Σ b_{2k} A^{2k}.
    W_ = b[1] * I;
    V = b[0] * I;
    for (int k = 1; k <= powers; ++k) W_ += b[2 * k + 1] * pow_[k - 1], V += b[2 * k] * pow_[k - 1];
  } else {
    const Eigen::MatrixXd &A2 = pow_[0], &A4 = pow_[1], &A6 = pow_[2];
    W1_ = b[13] * A6 + b[11] * A4 + b[9] * A2;
    Z1_ = b[12] * A6 + b[10] * A4 + b[8] * A2;
    W_ = b[7] * A6 + b[5] * A4 + b[3] * A2 + b[1] * I;
    W_.noalias() += A6 * W1_;
    V = b[6] * A6 + b[4] * A4 + b[2] * A2 + b[0] * I;
    V.noalias() += A6 * Z1_;
  }
  Eigen::MatrixXd U(n, n);
  U.noalias() = A_ * W_;
  lu_.compute(V - U);
  R_.resize(s + 1);
  R_[0] = lu_.solve(U + V);
  for (int i = 0; i < s; ++i) R_[i + 1].noalias() = R_[i] * R_[i];
  M_.resize(powers);
}

void ExpFrechetPade::frechet(const Eigen::MatrixXd& E, Eigen::MatrixXd& L) {
  const Eigen::Index n = A_.rows();
  if (E.rows() != n || E.cols() != n) throw std::invalid_argument("ExpFrechetPade: E must match Ω");
  const double* b = pade_coefficients(degree_);
  const int powers = static_cast<int>(pow_.size());
  E_ = scale_ * E;
  // M_{2k} = L_{x^{2k}}(A, E): M₂ = A E + E A, M_{2k} = A^{2k−2} M₂ + M_{2k−2} A².
  M_[0].noalias() = A_ * E_;
  M_[0].noalias() += E_ * A_;
  for (int k = 1; k < powers; ++k) {
    M_[k].noalias() = pow_[k - 1] * M_[0];
    M_[k].noalias() += M_[k - 1] * pow_[0];
  }
  if (degree_ < 13) {
    Lw_ = b[3] * M_[0];
    Lv_ = b[2] * M_[0];
    for (int k = 2; k <= powers; ++k) Lw_ += b[2 * k + 1] * M_[k - 1], Lv_ += b[2 * k] * M_[k - 1];
  } else {
    const Eigen::MatrixXd &M2 = M_[0], &M4 = M_[1], &M6 = M_[2], &A6 = pow_[2];
    T_ = b[13] * M6 + b[11] * M4 + b[9] * M2;  // L_{W₁}
    Lw_ = b[7] * M6 + b[5] * M4 + b[3] * M2;
    Lw_.noalias() += A6 * T_;
    Lw_.noalias() += M6 * W1_;
    T_ = b[12] * M6 + b[10] * M4 + b[8] * M2;  // L_{Z₁}
    Lv_ = b[6] * M6 + b[4] * M4 + b[2] * M2;
    Lv_.noalias() += A6 * T_;
    Lv_.noalias() += M6 * Z1_;
  }
  Lu_.noalias() = A_ * Lw_;
  Lu_.noalias() += E_ * W_;
  // (V − U) L = (L_U + L_V) + (L_U − L_V) R₀, then L ← R_i L + L R_i per squaring.
  T_ = Lu_ + Lv_;
  Lu_ -= Lv_;
  T_.noalias() += Lu_ * R_[0];
  L = lu_.solve(T_);
  for (std::size_t i = 0; i + 1 < R_.size(); ++i) {
    T_.noalias() = R_[i] * L;
    T_.noalias() += L * R_[i];
    L.swap(T_);
  }
}

std::vector<Eigen::MatrixXd> exp_frechet_many(const Eigen::MatrixXd& Omega,
                                              const std::vector<Eigen::MatrixXd>& directions) {
  ExpFrechetPade f(Omega);
  std::vector<Eigen::MatrixXd> out(directions.size());
  for (std::size_t i = 0; i < directions.size(); ++i) f.frechet(directions[i], out[i]);
  return out;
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
    const Eigen::MatrixXd dE = ExpFrechetPade(s.Omega).frechet(dOmega);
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
    const Eigen::MatrixXd dE = ExpFrechetPade(s.Omega).frechet(dOmega);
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
