#include "rotoropt/stability/multiblade.hpp"

#include <fmt/format.h>

#include <Eigen/Dense>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "rotoropt/core/assignment.hpp"
#include "rotoropt/core/errors.hpp"
#include "rotoropt/stability/periodic_interpolation.hpp"

namespace rotoropt::stability {

namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;

// Coordinate k of the Coleman transform: 0 collective; 2h−1, 2h the cosine and sine of harmonic h;
// N_b − 1 the differential (even N_b).
int harmonics_of(int blades) {
  return (blades - 1) / 2;
}
bool has_differential(int blades) {
  return blades % 2 == 0 && blades >= 2;
}

FixedFrameCoupling coupling_at(const FixedFrameStates& f, double psi) {
  if (f.coupling) return f.coupling(psi);
  const Eigen::VectorXd w = periodic_interpolation_weights(static_cast<int>(f.samples.size()), psi);
  FixedFrameCoupling out = f.samples[0];
  out.B_nu *= w[0], out.F_p *= w[0], out.F_v *= w[0], out.F_a *= w[0], out.F_nu *= w[0];
  for (std::size_t i = 1; i < f.samples.size(); ++i) {
    const FixedFrameCoupling& s = f.samples[i];
    out.B_nu += w[i] * s.B_nu, out.F_p += w[i] * s.F_p, out.F_v += w[i] * s.F_v;
    out.F_a += w[i] * s.F_a, out.F_nu += w[i] * s.F_nu;
  }
  return out;
}

void check_fixed(const FixedFrameStates& f, int n) {
  const int nf = f.size();
  if (nf == 0) return;
  const auto bad = [](const char* what) {
    throw std::invalid_argument(fmt::format("multiblade stability: {}", what));
  };
  if (f.mass.rows() != nf || f.mass.cols() != nf || f.damping.rows() != nf || f.damping.cols() != nf)
    bad("M_f and D_f must be n_f x n_f");
  if (!f.coupling && f.samples.empty()) bad("fixed states without coupling blocks");
  const auto check = [&](const FixedFrameCoupling& c) {
    if (c.B_nu.rows() != n || c.B_nu.cols() != nf || c.F_p.rows() != nf || c.F_p.cols() != n ||
        c.F_v.rows() != nf || c.F_v.cols() != n || c.F_a.rows() != nf || c.F_a.cols() != n ||
        c.F_nu.rows() != nf || c.F_nu.cols() != nf)
      bad("coupling blocks of the wrong size (B_nu n x n_f, F_p, F_v, F_a n_f x n, F_nu n_f x n_f)");
  };
  if (f.coupling)
    check(f.coupling(0.0));
  else
    for (const auto& s : f.samples) check(s);
}

// The dense state matrix of (MB-1) at ψ, X = (δp_1 … δp_Nb, δṗ_1 … δṗ_Nb, δν).
Eigen::MatrixXd dense_state_matrix(const FloquetResult& blade, const FixedFrameStates& fixed, int nb,
                                   double psi, const Eigen::PartialPivLU<Eigen::MatrixXd>* mass_lu) {
  const int n = static_cast<int>(blade.labels.size()), nf = fixed.size(), N = nb * n;
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(2 * N + nf, 2 * N + nf);
  Eigen::MatrixXd G = Eigen::MatrixXd::Zero(nf, 2 * N + nf);
  for (int b = 0; b < nb; ++b) {
    const double psi_b = psi + kTwoPi * b / nb;
    const PerturbationMatrices pm = interpolate_matrices(blade.samples, psi_b);
    const Eigen::PartialPivLU<Eigen::MatrixXd> lu(pm.M);
    const Eigen::MatrixXd MK = lu.solve(pm.K), MC = lu.solve(pm.C);
    A.block(b * n, N + b * n, n, n).setIdentity();
    A.block(N + b * n, b * n, n, n) = -MK;
    A.block(N + b * n, N + b * n, n, n) = -MC;
    if (nf == 0) continue;
    const FixedFrameCoupling cp = coupling_at(fixed, psi_b);
    const Eigen::MatrixXd MB = lu.solve(cp.B_nu);
    A.block(N + b * n, 2 * N, n, nf) = -MB;
    // δp̈_m of (MB-1) substituted into the fixed-state equation.
    G.block(0, b * n, nf, n) += cp.F_p - cp.F_a * MK;
    G.block(0, N + b * n, nf, n) += cp.F_v - cp.F_a * MC;
    G.block(0, 2 * N, nf, nf) += cp.F_nu - cp.F_a * MB;
  }
  if (nf > 0) {
    G.block(0, 2 * N, nf, nf) -= fixed.damping;
    A.bottomRows(nf) = mass_lu->solve(G);
  }
  return A;
}

// Magnus over [ψ₀, ψ₀ + T_p] in the scaled azimuth τ = N_b (ψ − ψ₀) ∈ [0, 2π]: dX/dτ = A/N_b, the
// same Ω step for step as in ψ.
MagnusPropagation propagate_period(const std::function<Eigen::MatrixXd(double)>& A, int nb, double psi0,
                                   int steps) {
  // An Eigen::MatrixXd, not the expression: that would refer to A's destroyed result.
  return magnus_propagate([&](double tau) -> Eigen::MatrixXd { return (1.0 / nb) * A(psi0 + tau / nb); },
                          steps);
}

}  // namespace

const MultibladeRoot* MultibladeResult::find(const std::string& label, const std::string& multiblade,
                                             int harmonic) const {
  for (const auto& r : roots)
    if (r.label == label && r.multiblade == multiblade && (harmonic == 0 || r.harmonic == harmonic))
      return &r;
  return nullptr;
}

std::string multiblade_name(const MultibladeRoot& r, int blades) {
  if (r.harmonic > 0 && blades >= 5) return fmt::format("{} {}", r.harmonic, r.multiblade);
  return r.multiblade;
}

std::string multiblade_root_name(const std::string& label, const std::string& multiblade, int harmonic,
                                 int blades) {
  if (multiblade == "fixed") return label;
  const bool numbered = harmonic > 0 && blades >= 5;
  return label + "_" + multiblade + (numbered ? std::to_string(harmonic) : std::string());
}

Eigen::MatrixXd coleman_matrix(int blades, int modes, double psi, bool derivative) {
  if (blades < 1 || modes < 1) throw std::invalid_argument("coleman_matrix: blades and modes must be >= 1");
  Eigen::MatrixXd t = Eigen::MatrixXd::Zero(blades, blades);
  for (int b = 0; b < blades; ++b) {
    const double psi_b = psi + kTwoPi * b / blades;
    t(b, 0) = derivative ? 0.0 : 1.0;
    for (int h = 1; h <= harmonics_of(blades); ++h) {
      t(b, 2 * h - 1) = derivative ? -h * std::sin(h * psi_b) : std::cos(h * psi_b);
      t(b, 2 * h) = derivative ? h * std::cos(h * psi_b) : std::sin(h * psi_b);
    }
    if (has_differential(blades)) t(b, blades - 1) = derivative ? 0.0 : ((b + 1) % 2 == 0 ? 1.0 : -1.0);
  }
  Eigen::MatrixXd out = Eigen::MatrixXd::Zero(blades * modes, blades * modes);
  for (int b = 0; b < blades; ++b)
    for (int k = 0; k < blades; ++k)
      out.block(b * modes, k * modes, modes, modes) = t(b, k) * Eigen::MatrixXd::Identity(modes, modes);
  return out;
}

Eigen::MatrixXd multiblade_transform(int blades, int modes, int fixed, double psi) {
  const int N = blades * modes;
  Eigen::MatrixXd out = Eigen::MatrixXd::Zero(2 * N + fixed, 2 * N + fixed);
  const Eigen::MatrixXd T = coleman_matrix(blades, modes, psi);
  out.topLeftCorner(N, N) = T;
  out.block(N, 0, N, N) = coleman_matrix(blades, modes, psi, true);
  out.block(N, N, N, N) = T;
  out.bottomRightCorner(fixed, fixed).setIdentity();
  return out;
}

MultibladeResult multiblade_stability(const FloquetResult& blade, const MultibladeSettings& settings,
                                      const FixedFrameStates& fixed) {
  const int nb = settings.blades, n = static_cast<int>(blade.labels.size()), nf = fixed.size();
  if (nb < 1) throw std::invalid_argument("multiblade stability: blades must be >= 1");
  if (blade.samples.empty() || n == 0 || blade.steps < 1)
    throw std::invalid_argument("multiblade stability: the blade-frame result has no samples or steps");
  check_fixed(fixed, n);
  const int N = nb * n, D = 2 * N + nf;
  MultibladeResult out;
  out.blades = nb;
  out.period = kTwoPi / nb;
  out.labels = blade.labels;
  out.omega = blade.omega;
  out.fixed_labels = fixed.labels;
  // S/N_b steps over T_p: the blade-frame Magnus points; ⌈S/N_b⌉ when N_b does not divide S.
  out.steps = (blade.steps + nb - 1) / nb;
  out.dense = nf > 0 || settings.dense;
  out.transition = Eigen::MatrixXd::Zero(D, D);

  if (!out.dense) {
    // Blockwise (n_f = 0): blade b spans ψ_b ∈ [2πb/N_b, 2π(b+1)/N_b] over the period.
    const bool reuse =
        blade.steps % nb == 0 && static_cast<int>(blade.propagation.steps.size()) == blade.steps;
    for (int b = 0; b < nb; ++b) {
      Eigen::MatrixXd phi;
      if (reuse) {
        phi = Eigen::MatrixXd::Identity(2 * n, 2 * n);
        for (int j = b * out.steps; j < (b + 1) * out.steps; ++j) phi = blade.propagation.steps[j].E * phi;
      } else {
        out.propagation.push_back(propagate_period(
            [&](double psi) { return state_matrix(interpolate_matrices(blade.samples, psi)); }, nb,
            kTwoPi * b / nb, out.steps));
        phi = out.propagation.back().transition;
      }
      for (int r = 0; r < 2; ++r)
        for (int c = 0; c < 2; ++c)
          out.transition.block(r * N + b * n, c * N + b * n, n, n) = phi.block(r * n, c * n, n, n);
    }
  } else {
    Eigen::PartialPivLU<Eigen::MatrixXd> mass_lu;
    if (nf > 0) {
      mass_lu.compute(fixed.mass);
      if (!(std::abs(mass_lu.determinant()) > 0.0))
        throw std::invalid_argument("multiblade stability: singular fixed-state mass M_f");
    }
    out.propagation.push_back(propagate_period(
        [&](double psi) { return dense_state_matrix(blade, fixed, nb, psi, &mass_lu); }, nb, 0.0, out.steps));
    out.transition = out.propagation.back().transition;
  }
  if (!out.transition.allFinite())
    throw ConvergenceError("multiblade stability: non-finite transition matrix");

  // (MB-2): Φ_MB = 𝒯(T_p)⁻¹ Φ(T_p, 0) 𝒯(0).
  const Eigen::MatrixXd T0 = multiblade_transform(nb, n, nf, 0.0);
  out.monodromy = multiblade_transform(nb, n, nf, out.period).partialPivLu().solve(out.transition * T0);
  // The differential coordinate of the relabelled blades at T_p is −q_d ((−1)^m with m → m+1): the
  // transformed system is T_p-periodic only up to that sign, A_MB(ψ + T_p) = D A_MB(ψ) D, so the
  // period's monodromy is D Φ_MB (without D, even N_b in forward flight gives wrong roots).
  if (has_differential(nb))
    for (int v = 0; v < 2; ++v) out.monodromy.middleRows(v * N + (nb - 1) * n, n) *= -1.0;
  Eigen::EigenSolver<Eigen::MatrixXd> es(out.monodromy);
  if (es.info() != Eigen::Success)
    throw ConvergenceError("multiblade stability: eigen-solution of the monodromy matrix did not converge");
  out.multipliers = es.eigenvalues();
  out.right = es.eigenvectors();
  if (!out.multipliers.allFinite() || !out.right.allFinite())
    throw ConvergenceError("multiblade stability: non-finite multipliers or eigenvectors");
  for (int k = 0; k < D; ++k)
    if (!(std::abs(out.multipliers[k]) > 0.0))
      throw ConvergenceError(fmt::format("multiblade stability: zero multiplier (root {} of {})", k + 1, D));

  // Categories: mode j × coordinate group g (0 collective, 2h−1 progressive h, 2h regressive h, N_b−1
  // differential), then the fixed states. Shares of each eigenvector in them, the cyclic pair split
  // by its phase: progressive q_s = −i q_c, regressive q_s = +i q_c (for e^{st}).
  const int cats = N + nf;
  Eigen::MatrixXd cost(cats, D), score = Eigen::MatrixXd::Zero(cats, D), miss = score;
  const Eigen::MatrixXcd blade_frame = T0.cast<std::complex<double>>() * out.right;  // X at ψ = 0
  const std::complex<double> I(0.0, 1.0);
  for (int c = 0; c < D; ++c) {
    const Eigen::VectorXcd x = out.right.col(c);
    Eigen::VectorXd share(cats);
    for (int j = 0; j < n; ++j) {
      const double w2 = std::max(out.omega[j] * out.omega[j], 1e-2);
      const auto q = [&](int k) { return x[k * n + j]; };
      const auto v = [&](int k) { return x[N + k * n + j]; };
      share[j * nb] = w2 * std::norm(q(0)) + std::norm(v(0));
      for (int h = 1; h <= harmonics_of(nb); ++h) {
        const int kc = 2 * h - 1, ks = 2 * h;
        share[j * nb + kc] = 0.5 * (w2 * std::norm(q(kc) + I * q(ks)) + std::norm(v(kc) + I * v(ks)));
        share[j * nb + ks] = 0.5 * (w2 * std::norm(q(kc) - I * q(ks)) + std::norm(v(kc) - I * v(ks)));
      }
      if (has_differential(nb)) share[j * nb + nb - 1] = w2 * std::norm(q(nb - 1)) + std::norm(v(nb - 1));
    }
    for (int i = 0; i < nf; ++i) share[N + i] = std::norm(x[2 * N + i]);
    const double total = share.sum();
    if (!(total > 0.0) || !std::isfinite(total))
      throw ConvergenceError(fmt::format("multiblade stability: non-finite share of multiplier {}", c + 1));
    share /= total;
    const double tie = 1e-9 * std::log(std::abs(out.multipliers[c]));  // toward the less damped root
    // The rotating-frame sense of mode j at ψ = 0, in [−1, 1]: +1 for blade motion e^{+iω_j ψ}. Of
    // each conjugate pair it picks the member that continues the blade-frame root (ω > 0).
    for (int j = 0; j < n; ++j) {
      const double wj = std::max(out.omega[j], 0.1);
      double num = 0.0, den = 0.0;
      for (int b = 0; b < nb; ++b) {
        const std::complex<double> p = blade_frame(b * n + j, c), pd = blade_frame(N + b * n + j, c);
        num += 2.0 * wj * (std::conj(p) * pd).imag();
        den += wj * wj * std::norm(p) + std::norm(pd);
      }
      const double sense = den > 0.0 ? num / den : 0.0;
      // The frequency each group expects in the fixed frame (ω, ω ± h, ω + N_b/2 for the differential
      // with D's sign) against this multiplier's, modulo N_b: a real multiplier locked to a multiple of
      // N_b/2 per rev has no phase to tell progressive from regressive, its frequency does.
      const double theta = std::arg(out.multipliers[c]) / out.period;
      const auto mismatch = [&](double target) {
        double best = 1e300;
        for (double th : {theta, -theta})
          best = std::min(best, std::abs(th + nb * std::round((target - th) / nb) - target));
        return std::min(best, 1.0);
      };
      for (int g = 0; g < nb; ++g) {
        const bool differential = has_differential(nb) && g == nb - 1;
        const int h = (g + 1) / 2;
        const double target = g == 0         ? out.omega[j]
                              : differential ? out.omega[j] + 0.5 * nb
                              : g % 2 == 1   ? out.omega[j] + h
                                             : out.omega[j] - h;
        score(j * nb + g, c) = share[j * nb + g] * 0.5 * (1.0 + sense);
        miss(j * nb + g, c) = mismatch(target);
        cost(j * nb + g, c) = -score(j * nb + g, c) + 0.25 * miss(j * nb + g, c) - tie;
      }
    }
    for (int i = 0; i < nf; ++i) cost(N + i, c) = -share[N + i] - tie;
  }
  if (!cost.allFinite()) throw ConvergenceError("multiblade stability: non-finite root identification cost");
  std::vector<int> match = solve_assignment(cost);
  // A group locked to a multiple of N_b/2 per rev has two real multipliers: report the less damped one
  // (the constraint-critical root) of the pair, as the blade frame does (floquet.cpp).
  std::vector<bool> taken(D, false);
  for (int cat = 0; cat < cats; ++cat) taken[match[cat]] = true;
  const auto is_real = [&](int c) {
    return std::abs(out.multipliers[c].imag()) <= 1e-12 * std::abs(out.multipliers[c]);
  };
  for (int cat = 0; cat < N; ++cat) {
    const int m0 = match[cat];
    if (!is_real(m0)) continue;
    int best = -1;
    for (int c = 0; c < D; ++c)
      if (!taken[c] && is_real(c) && miss(cat, c) <= miss(cat, m0) + 0.1 &&
          (best < 0 || score(cat, c) > score(cat, best)))
        best = c;
    if (best >= 0 && score(cat, best) > 0.5 * score(cat, m0) &&
        std::abs(out.multipliers[best]) > std::abs(out.multipliers[m0])) {
      taken[m0] = false;
      taken[best] = true;
      match[cat] = best;
    }
  }

  for (int cat = 0; cat < cats; ++cat) {
    MultibladeRoot r;
    r.eigen_index = match[cat];
    r.multiplier = out.multipliers[r.eigen_index];
    r.real = std::log(std::abs(r.multiplier)) / out.period;
    const double theta = std::arg(r.multiplier) / out.period;  // ω modulo N_b
    // θ + N_b k nearest the target.
    const auto nearest = [&](double th, double target) { return th + nb * std::round((target - th) / nb); };
    if (cat >= N) {
      r.label = fixed.labels[cat - N];
      r.multiblade = "fixed";
      r.imag = std::abs(theta);
      if (theta < 0.0) r.multiplier = std::conj(r.multiplier);
    } else {
      const int j = cat / nb, g = cat % nb;
      r.label = out.labels[j];
      r.mode = j;
      const double w = out.omega[j];
      if (g == 0 || (has_differential(nb) && g == nb - 1)) {
        r.multiblade = g == 0 ? "collective" : "differential";
        // Either member of the pair: the sign nearest the blade-frame frequency. The differential's
        // multiplier carries D's −1 = e^{iπ}: N_b/2 per rev, taken off again.
        const double off = g == 0 ? 0.0 : 0.5 * nb;
        const double plus = nearest(theta, w + off) - off, minus = nearest(-theta, w + off) - off;
        r.imag = std::abs(plus - w) <= std::abs(minus - w) ? plus : minus;
        if (r.imag != plus) r.multiplier = std::conj(r.multiplier);
      } else {
        r.harmonic = (g + 1) / 2;
        const bool progressive = g % 2 == 1;
        r.multiblade = progressive ? "progressive" : "regressive";
        r.imag = nearest(theta, progressive ? w + r.harmonic : w - r.harmonic);
      }
    }
    const double mag = std::hypot(r.real, r.imag);
    r.damping_ratio = mag > 0.0 ? -r.real / mag : 0.0;
    out.roots.push_back(r);
  }
  return out;
}

}  // namespace rotoropt::stability
