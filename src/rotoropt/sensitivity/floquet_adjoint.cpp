#include "rotoropt/sensitivity/floquet_adjoint.hpp"

#include <fmt/format.h>

#include <Eigen/Dense>
#include <array>
#include <cmath>
#include <complex>
#include <numbers>
#include <stdexcept>

#include "rotoropt/core/dual.hpp"
#include "rotoropt/core/jet.hpp"
#include "rotoropt/response/local_inputs.hpp"
#include "rotoropt/response/periodic_response.hpp"
#include "rotoropt/sensitivity/magnus_sensitivity.hpp"

namespace rotoropt::sensitivity {

namespace {

using response::kControls;
using response::kSdv;
using response::kSdw;
using response::kSlots;
using response::kSphi;
using response::kSu;
using response::kSv;
using response::kSw;

constexpr double kTwoPi = 2.0 * std::numbers::pi;
constexpr int kSec = section::SectionProperties<double>::size;
constexpr std::array<int, 6> kRateSlot = {kSu, kSv, kSdv, kSw, kSdw, kSphi};
// Inner Jet: the stability coordinates δp, δṗ, δp̈ of up to six modes (zero padded).
constexpr int kStab = 6;
constexpr int kJs = 3 * kStab;
using JetS = Jet<kJs>;
// Outer directions: the local inputs that move with the design. Field values (10), rates (6),
// accelerations (6), u_f and its rates (3), the section properties (10), the tension, the controls.
constexpr int kState = 25;
constexpr int kSecAt = kState;
constexpr int kTenAt = kSecAt + kSec;
constexpr int kCtlAt = kTenAt + 1;
constexpr int kIn = kCtlAt + kControls;
using MD = MultiDual<JetS, kIn>;
using Mat6 = Eigen::Matrix<double, kStab, kStab>;
using Vec6 = Eigen::Matrix<double, kStab, 1>;
using Slot6 = Eigen::Matrix<double, kSlots, kStab>;
using SlotVec = Eigen::Matrix<double, kSlots, 1>;
using Weights = Eigen::Matrix<double, kStab, kJs>;  // [W_K W_C W_M] on the padded blocks
using InRow = Eigen::Matrix<double, 1, kIn>;

// What one function (α or ω of a root) accumulates.
struct Accumulator {
  BladeModelAdjoint model;
  Eigen::MatrixXd harmonics;
  Eigen::Matrix<double, kControls, 1> controls = Eigen::Matrix<double, kControls, 1>::Zero();
  std::vector<double> tension, tension_own;   // per element: Σ T̄, Σ T̄ ∫_x^{x_e+1}
  Eigen::VectorXd P, Pd, Pdd;                 // ∂/∂(p, ṗ, p̈) at the current Magnus point
  Mat6 WK = Mat6::Zero(), WC = Mat6::Zero();  // Σ over the Magnus points (root rows, damping)
};

class TangentAdjoint {
 public:
  TangentAdjoint(const stability::PerturbationModel& pm, int functions)
      : pm_(pm), model_(pm.model()), R_(pm.rows()) {
    const response::ModalBasis& b = model_.basis;
    m_ = b.modes;
    n_ = static_cast<int>(R_.size());
    const int ne = static_cast<int>(model_.sections.size());
    T_outer_ = response::outer_tension(model_);
    acc_.resize(functions);
    for (auto& a : acc_) {
      a.model = zero_model_adjoint(model_);
      a.harmonics.setZero(pm.response_modes(), pm.harmonics().cols());
      a.tension.assign(ne, 0.0), a.tension_own.assign(ne, 0.0);
      a.P.setZero(m_), a.Pd = a.P, a.Pdd = a.P;
    }
    P_.setZero(m_), Pd_ = P_, Pdd_ = P_;
    Gp_.resize(m_), Gpd_.resize(m_), Gpdd_.resize(m_);
    tmp_.resize(m_);
  }

  // Σ_q w ⟨W_f, tangent_q(ψ)⟩ pulled back for every function f (W as the Weights layout).
  void at(double psi, const std::vector<Weights>& W) {
    const response::ModalBasis& b = model_.basis;
    const int n = n_, mr = pm_.response_modes();
    response::harmonic_state(pm_.harmonics(), psi, p_, pd_, pdd_);
    P_.head(mr) = p_, Pd_.head(mr) = pd_, Pdd_.head(mr) = pdd_;
    for (std::size_t f = 0; f < acc_.size(); ++f) {
      Accumulator& a = acc_[f];
      a.P.setZero(), a.Pd.setZero(), a.Pdd.setZero();
      a.WK += W[f].leftCols<kStab>(), a.WC += W[f].middleCols<kStab>(kStab);
    }
    const std::vector<double>& xe = model_.element_ends;
    BR_.setZero(), GpR_.setZero(), GpdR_.setZero(), GpddR_.setZero(), GRR_.setZero();
    for (std::size_t q = 0; q < b.points.size(); ++q) {
      const response::SectionPoint& pt = b.points[q];
      const int pe = pt.element;
      const auto& B = b.B[q];
      const auto& G = b.G[q];
      const double tpm = response::tension_per_mass(model_.rotor, pt.x, xe[pe + 1]);
      const double tension = T_outer_[pe] + model_.sections[pe].mass * tpm;
      sv_.noalias() = B * P_, sd_.noalias() = B * Pd_, sdd_.noalias() = B * Pdd_;
      Gp_.noalias() = G * P_;
      Gpd_.noalias() = G * Pd_;
      Gpdd_.noalias() = G * Pdd_;
      uf_ = -0.5 * P_.dot(Gp_), uf_t_ = -P_.dot(Gpd_), uf_tt_ = -(Pd_.dot(Gpd_) + P_.dot(Gpdd_));
      for (int i = 0; i < n; ++i) {
        BR_.col(i) = B.col(R_[i]);
        GpR_[i] = Gp_[R_[i]], GpdR_[i] = Gpd_[R_[i]], GpddR_[i] = Gpdd_[R_[i]];
        for (int j = 0; j < n; ++j) GRR_(i, j) = G(R_[i], R_[j]);
      }
      pass(pt, psi, tension);
      for (std::size_t f = 0; f < acc_.size(); ++f) pull_back(static_cast<int>(q), pt, tpm, W[f], acc_[f]);
    }
    // p = H₀ + Σ_n cos nψ a_n + sin nψ b_n and its rates: the transpose onto the harmonics.
    const int nh = static_cast<int>((pm_.harmonics().cols() - 1) / 2);
    for (auto& a : acc_) {
      a.harmonics.col(0) += a.P.head(mr);
      for (int k = 1; k <= nh; ++k) {
        const double c = std::cos(k * psi), s = std::sin(k * psi), kk = double(k * k);
        a.harmonics.col(2 * k - 1) += c * a.P.head(mr) - k * s * a.Pd.head(mr) - kk * c * a.Pdd.head(mr);
        a.harmonics.col(2 * k) += s * a.P.head(mr) + k * c * a.Pd.head(mr) - kk * s * a.Pdd.head(mr);
      }
    }
  }

  // Root springs, lag damper and modal damping (ψ-independent), and the tension folded into the
  // masses (T(x) = T_outer[e] + m_e ∫_x^{x_e+1}, T_outer[e] = Σ_{k>e} m_k ∫_k).
  void finish() {
    const response::ModalBasis& b = model_.basis;
    const int n = n_, ne = static_cast<int>(model_.sections.size());
    const std::vector<double>& xe = model_.element_ends;
    for (auto& a : acc_) {
      const Mat6 SK = a.WK + a.WK.transpose(), SC = a.WC + a.WC.transpose();
      if (model_.articulated)
        for (int i = 0; i < n; ++i)
          for (int j = 0; j < n; ++j) {
            a.model.root_dw[R_[i]] += model_.flap_spring * SK(i, j) * b.root_dw[R_[j]];
            a.model.root_dv[R_[i]] +=
                (model_.lag_spring * SK(i, j) + model_.lag_damper * SC(i, j)) * b.root_dv[R_[j]];
          }
      if (model_.structural_damping > 0.0)
        for (int i = 0; i < n; ++i) a.model.omega[R_[i]] += 2.0 * model_.structural_damping * a.WC(i, i);
      double inboard = 0.0;  // Σ T̄ over the points inboard of element e
      for (int e = 0; e < ne; ++e) {
        a.model.sections[e].mass +=
            a.tension_own[e] + inboard * response::tension_per_mass(model_.rotor, xe[e], xe[e + 1]);
        inboard += a.tension[e];
      }
    }
  }

  std::vector<Accumulator>& accumulators() { return acc_; }

 private:
  // The forward-over-forward pass: the Jet parts as the direct method's (s = B(p + δp), ...), the
  // outer directions unit changes of the local inputs.
  void pass(const response::SectionPoint& pt, double psi, double tension) {
    const int pe = pt.element;
    const auto& ctl = pm_.controls();
    auto seeded = [](double v, const Vec6& r0, const Vec6& r1, const Vec6& r2, int dir) {
      JetS j(v);
      j.v.segment<kStab>(0) = r0;
      j.v.segment<kStab>(kStab) = r1;
      j.v.segment<kStab>(2 * kStab) = r2;
      MD x(j);
      x.da[dir] = 1.0;
      return x;
    };
    const Vec6 z = Vec6::Zero();
    response::LocalState<MD> st;
    MD* rates[6] = {&st.u_t, &st.v_t, &st.dv_t, &st.w_t, &st.dw_t, &st.phi_t};
    MD* accs[6] = {&st.u_tt, &st.v_tt, &st.dv_tt, &st.w_tt, &st.dw_tt, &st.phi_tt};
    for (int k = 0; k < kSlots; ++k) st.s[k] = seeded(sv_[k], BR_.row(k).transpose(), z, z, k);
    for (int k = 0; k < 6; ++k) {
      const int r = kRateSlot[k];
      *rates[k] = seeded(sd_[r], z, BR_.row(r).transpose(), z, kSlots + k);
      *accs[k] = seeded(sdd_[r], z, z, BR_.row(r).transpose(), kSlots + 6 + k);
    }
    st.uf = seeded(uf_, -GpR_, z, z, 22);
    st.uf_t = seeded(uf_t_, -GpdR_, -GpR_, z, 23);
    st.uf_tt = seeded(uf_tt_, -GpddR_, -2.0 * GpdR_, -GpR_, 24);
    section::SectionProperties<MD> sec;
    for (int i = 0; i < kSec; ++i) {
      sec[i] = MD(JetS(model_.sections[pe][i]));
      sec[i].da[kSecAt + i] = 1.0;
    }
    response::Controls<MD> cd{MD(JetS(ctl[0])), MD(JetS(ctl[1])), MD(JetS(ctl[2])), MD(JetS(ctl[3])),
                              MD(JetS(ctl[4]))};
    MD* cds[kControls] = {&cd.theta0, &cd.theta1c, &cd.theta1s, &cd.lambda, &cd.alpha_s};
    for (int k = 0; k < kControls; ++k) cds[k]->da[kCtlAt + k] = 1.0;
    MD T{JetS(tension)};
    T.da[kTenAt] = 1.0;
    const response::LocalOutput<MD> o =
        response::section_loads_at_tension<MD, MD>(pt, sec, model_.rotor, model_.aero, st, cd, psi, T);
    for (int k = 0; k < kSlots; ++k) {
      Jg_.row(k) = o.g[k].a.v.transpose();
      Jx_.row(k) = o.g[k].da.leftCols<kState>();
      H_[k] = o.g[k].dv;
    }
    JN_ = o.axial_load.a.v.transpose();
    Jx_.row(kSlots) = o.axial_load.da.leftCols<kState>();
    H_[kSlots] = o.axial_load.dv;
    dN_ = o.axial_load.da;
    N_ = o.axial_load.a.a;
  }

  // Φ = w [⟨W, BRᵀ Jg + GpR JN⟩ + N ⟨W_K, GRR⟩] (Eq. 11) pulled back to the local inputs, the maps
  // BR, Gp, GRR, then to B_q, G_q, p, ṗ, p̈, the sections, the tension and the controls.
  void pull_back(int q, const response::SectionPoint& pt, double tpm, const Weights& W, Accumulator& a) {
    const response::ModalBasis& b = model_.basis;
    const auto& B = b.B[q];
    const auto& G = b.G[q];
    const int n = n_, pe = pt.element;
    const double w = pt.weight;
    // Output weights on (g, N_x) per stability coordinate.
    U_.topRows<kSlots>().noalias() = w * BR_ * W;
    U_.row(kSlots).noalias() = w * GpR_.transpose() * W;
    const double cN = w * W.leftCols<kStab>().cwiseProduct(GRR_).sum();
    // Second order: ∂Φ/∂x = Σ_{k,c} U_kc ∂²out_k/∂δ_c∂x + cN ∂N/∂x.
    InRow xb = cN * dN_;
    for (int k = 0; k <= kSlots; ++k) xb.noalias() += U_.row(k) * H_[k];
    // First order through the seed map S (Jout = J_x S): S̄ = J_xᵀ U.
    Sb_.noalias() = Jx_.transpose() * U_;
    // Output map: ∂Φ/∂BR = w Jg Wᵀ, ∂Φ/∂GpR = w W JNᵀ, ∂Φ/∂GRR = w N W_K.
    BRb_.noalias() = w * Jg_ * W.transpose();
    Vec6 gp = w * W * JN_.transpose(), gpd = Vec6::Zero(), gpdd = Vec6::Zero();
    // The seed rows: s ← BR (δp), rates ← BR (δṗ), accelerations ← BR (δp̈), u_f ← −Gp rows.
    for (int k = 0; k < kSlots; ++k) BRb_.row(k) += Sb_.block<1, kStab>(k, 0);
    for (int k = 0; k < 6; ++k) {
      const int r = kRateSlot[k];
      BRb_.row(r) += Sb_.block<1, kStab>(kSlots + k, kStab) + Sb_.block<1, kStab>(kSlots + 6 + k, 2 * kStab);
    }
    gp -= Sb_.block<1, kStab>(22, 0).transpose() + Sb_.block<1, kStab>(23, kStab).transpose() +
          Sb_.block<1, kStab>(24, 2 * kStab).transpose();
    gpd -= Sb_.block<1, kStab>(23, 0).transpose() + 2.0 * Sb_.block<1, kStab>(24, kStab).transpose();
    gpdd -= Sb_.block<1, kStab>(24, 0).transpose();
    // Local state inputs: s = B p, rates, accelerations, u_f = −½ pᵀGp, u̇_f = −pᵀGṗ, ü_f = −(ṗᵀGṗ + pᵀGp̈).
    SlotVec sb = xb.leftCols<kSlots>().transpose(), sdb = SlotVec::Zero(), sddb = SlotVec::Zero();
    for (int k = 0; k < 6; ++k) sdb[kRateSlot[k]] = xb[kSlots + k], sddb[kRateSlot[k]] = xb[kSlots + 6 + k];
    const double ufb = xb[22], uftb = xb[23], ufttb = xb[24];
    auto& Bb = a.model.B[q];
    auto& Gb = a.model.G[q];
    Bb.noalias() += sb * P_.transpose();
    Bb.noalias() += sdb * Pd_.transpose();
    Bb.noalias() += sddb * Pdd_.transpose();
    a.P.noalias() += B.transpose() * sb;
    a.Pd.noalias() += B.transpose() * sdb;
    a.Pdd.noalias() += B.transpose() * sddb;
    Gb.noalias() -= (0.5 * ufb) * P_ * P_.transpose();
    Gb.noalias() -= uftb * P_ * Pd_.transpose();
    Gb.noalias() -= ufttb * Pd_ * Pd_.transpose();
    Gb.noalias() -= ufttb * P_ * Pdd_.transpose();
    a.P -= ufb * Gp_ + uftb * Gpd_ + ufttb * Gpdd_;  // G symmetric
    a.Pd -= uftb * Gp_ + 2.0 * ufttb * Gpd_;
    a.Pdd -= ufttb * Gp_;
    // The maps onto the stability columns.
    for (int i = 0; i < n; ++i) {
      const int ri = R_[i];
      Bb.col(ri) += BRb_.col(i);
      Gb.row(ri) += gp[i] * P_.transpose() + gpd[i] * Pd_.transpose() + gpdd[i] * Pdd_.transpose();
      tmp_ = G.row(ri).transpose();
      a.P += gp[i] * tmp_, a.Pd += gpd[i] * tmp_, a.Pdd += gpdd[i] * tmp_;
      for (int j = 0; j < n; ++j) Gb(ri, R_[j]) += w * N_ * W(i, j);
    }
    for (int i = 0; i < kSec; ++i) a.model.sections[pe][i] += xb[kSecAt + i];
    a.tension[pe] += xb[kTenAt];
    a.tension_own[pe] += xb[kTenAt] * tpm;
    a.controls += xb.segment<kControls>(kCtlAt).transpose();
  }

  const stability::PerturbationModel& pm_;
  const response::BladeModel& model_;
  const std::vector<int>& R_;
  int m_ = 0, n_ = 0;
  std::vector<double> T_outer_;
  std::vector<Accumulator> acc_;
  Eigen::VectorXd p_, pd_, pdd_, P_, Pd_, Pdd_, Gp_, Gpd_, Gpdd_, tmp_;
  // The current point's base state, maps and pass outputs.
  SlotVec sv_, sd_, sdd_;
  double uf_ = 0.0, uf_t_ = 0.0, uf_tt_ = 0.0, N_ = 0.0;
  Slot6 BR_;
  Vec6 GpR_, GpdR_, GpddR_;
  Mat6 GRR_;
  Eigen::Matrix<double, kSlots, kJs> Jg_;
  Eigen::Matrix<double, 1, kJs> JN_;
  Eigen::Matrix<double, kSlots + 1, kState> Jx_;
  std::array<Eigen::Matrix<double, kJs, kIn>, kSlots + 1> H_;
  InRow dN_;
  Eigen::Matrix<double, kSlots + 1, kJs> U_;
  Eigen::Matrix<double, kState, kJs> Sb_;
  Slot6 BRb_;
};

}  // namespace

std::vector<RootAdjoint> floquet_root_adjoint(const stability::PerturbationModel& pm,
                                              const stability::FloquetResult& floquet,
                                              const std::vector<std::string>& labels) {
  const stability::MagnusPropagation& prop = floquet.propagation;
  const int n = pm.size(), nr = static_cast<int>(labels.size());
  if (n > kStab)
    throw std::invalid_argument(
        fmt::format("Floquet adjoint: {} stability modes, at most {} are supported", n, kStab));
  if (prop.steps.empty() || prop.transition.rows() != 2 * n || floquet.right.rows() != 2 * n ||
      floquet.left.rows() != 2 * n)
    throw std::invalid_argument(
        fmt::format("Floquet adjoint: the Floquet result is not that of a {}-mode perturbation model", n));
  // Per root: the sweeps, 1/λ and the sign of ω's branch (as floquet_root_sensitivity).
  std::vector<MultiplierSweep> sweep;
  std::vector<std::complex<double>> inv_lambda(nr);
  std::vector<double> wsign(nr);
  for (int k = 0; k < nr; ++k) {
    const stability::StabilityRoot* r = floquet.find(labels[k]);
    if (!r) throw std::invalid_argument(fmt::format("Floquet adjoint: no root {}", labels[k]));
    if (r->eigen_index < 0 || r->eigen_index >= 2 * n)
      throw std::invalid_argument(fmt::format("Floquet adjoint: root {} has no eigenvector", r->label));
    sweep.push_back(
        multiplier_sweep(prop, floquet.right.col(r->eigen_index), floquet.left.col(r->eigen_index)));
    const double theta = std::abs(std::arg(r->multiplier)) / kTwoPi;
    const double plus = std::abs(r->imag - theta - std::round(r->imag - theta));
    const double minus = std::abs(r->imag + theta - std::round(r->imag + theta));
    wsign[k] = (plus <= minus ? 1.0 : -1.0) * (std::arg(r->multiplier) < 0.0 ? -1.0 : 1.0);
    inv_lambda[k] = 1.0 / r->multiplier;
  }
  const int nf = 2 * nr;  // f = 2k: α, 2k + 1: ω
  TangentAdjoint ta(pm, nf);
  const auto cg = stability::magnus_gauss_points();
  const double h = prop.h, kc = std::sqrt(3.0) / 12.0 * h * h;
  std::vector<Eigen::MatrixXd> Ob(nf);
  std::array<Eigen::MatrixXd, 2> Z;
  std::vector<Weights> W(nf);
  Eigen::MatrixXd Ab, YK, YC;
  for (std::size_t j = 0; j < prop.steps.size(); ++j) {
    const stability::MagnusStep& step = prop.steps[j];
    // Ω̄ of α and ω: Re, ±Im of Z/λ over T, Z = L_exp(Ωᵀ, a bᵀ) (Eq. 10, 12).
    const double scale = std::max(step.Omega.cwiseAbs().colwise().sum().maxCoeff(), 1e-300);
    for (int k = 0; k < nr; ++k) {
      const Eigen::MatrixXcd ab = sweep[k].backward[j] * sweep[k].forward[j].transpose();
      for (int part = 0; part < 2; ++part) {
        const Eigen::MatrixXd Wp = part == 0 ? Eigen::MatrixXd(ab.real()) : Eigen::MatrixXd(ab.imag());
        const double wn = Wp.cwiseAbs().colwise().sum().maxCoeff();
        if (wn == 0.0)
          Z[part].setZero(Wp.rows(), Wp.cols());
        else
          Z[part] = exp_frechet(step.Omega.transpose(), (scale / wn) * Wp).frechet * (wn / scale);
      }
      const double lr = inv_lambda[k].real(), li = inv_lambda[k].imag();
      Ob[2 * k] = (lr * Z[0] - li * Z[1]) / kTwoPi;
      Ob[2 * k + 1] = wsign[k] * (li * Z[0] + lr * Z[1]) / kTwoPi;
    }
    for (int g = 0; g < 2; ++g) {
      const double psi = (static_cast<double>(j) + cg[g]) * h;
      const Eigen::MatrixXd& A = g == 0 ? step.A1 : step.A2;
      const Eigen::MatrixXd& Ao = g == 0 ? step.A2 : step.A1;
      const Eigen::PartialPivLU<Eigen::MatrixXd> lu(pm.at(psi).M.transpose());
      for (int f = 0; f < nf; ++f) {
        // Adjoint of dΩ = h/2 (dA₁ + dA₂) + κh² (dA₂A₁ + A₂dA₁ − dA₁A₂ − A₁dA₂).
        if (g == 0)
          Ab = 0.5 * h * Ob[f] + kc * (Ao.transpose() * Ob[f] - Ob[f] * Ao.transpose());
        else
          Ab = 0.5 * h * Ob[f] + kc * (Ob[f] * Ao.transpose() - Ao.transpose() * Ob[f]);
        // Adjoint of dA = −M⁻¹[dK + dM A_K, dC + dM A_C] (lower blocks).
        YK = -lu.solve(Ab.bottomLeftCorner(n, n));
        YC = -lu.solve(Ab.bottomRightCorner(n, n));
        W[f].setZero();
        W[f].block(0, 0, n, n) = YK;
        W[f].block(0, kStab, n, n) = YC;
        W[f].block(0, 2 * kStab, n, n) =
            YK * A.bottomLeftCorner(n, n).transpose() + YC * A.bottomRightCorner(n, n).transpose();
      }
      ta.at(psi, W);
    }
  }
  ta.finish();
  std::vector<RootAdjoint> out(nr);
  auto& acc = ta.accumulators();
  for (int k = 0; k < nr; ++k) {
    out[k].label = labels[k];
    out[k].model_real = std::move(acc[2 * k].model);
    out[k].model_imag = std::move(acc[2 * k + 1].model);
    out[k].harmonics_real = std::move(acc[2 * k].harmonics);
    out[k].harmonics_imag = std::move(acc[2 * k + 1].harmonics);
    out[k].controls_real = acc[2 * k].controls;
    out[k].controls_imag = acc[2 * k + 1].controls;
  }
  return out;
}

}  // namespace rotoropt::sensitivity
