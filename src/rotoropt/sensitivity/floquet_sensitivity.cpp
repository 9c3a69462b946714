#include "rotoropt/sensitivity/floquet_sensitivity.hpp"

#include <fmt/format.h>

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
// Local inputs as evaluate_blade seeds them: field values (10), rates (6), accelerations (6), u_f and
// its two rates (3); not the controls (M, C, K need no ∂/∂controls). The dual part carries the
// design direction.
constexpr int kLocal = 25;
constexpr int kJet = kLocal;
using JetT = Jet<kJet>;
using DualT = Dual<JetT>;
constexpr std::array<int, 6> kRateSlot = {kSu, kSv, kSdv, kSw, kSdw, kSphi};
constexpr int kOut = kSlots + 1;  // g (10) and the axial load: the root loads are not needed here
constexpr int kSec = section::SectionProperties<double>::size;
using LocalJac = Eigen::Matrix<double, kOut, kJet>;
using SlotRows = Eigen::Matrix<double, kSlots, Eigen::Dynamic>;
using RateRows = Eigen::Matrix<double, 6, Eigen::Dynamic>;
// The fast path: the Jet seeded with the stability coordinates (δp, δṗ, δp̈ of up to kStab modes,
// fewer padded with zeros), so M, C, K come from the Jet parts with no chain product; the design
// directions of a batch of variables share one value part (MultiDual, batches of 4, 8, 16 or 30).
constexpr int kStab = 6;
constexpr int kJs = 3 * kStab;
using JetS = Jet<kJs>;
using Mat6 = Eigen::Matrix<double, kStab, kStab>;
using Vec6 = Eigen::Matrix<double, kStab, 1>;
using Slot6 = Eigen::Matrix<double, kSlots, kStab>;
using SlotVec = Eigen::Matrix<double, kSlots, 1>;
using Blocks = std::array<Mat6, 3>;  // K, C, M

// The stability-mode blocks of the exact tangent and their directional derivatives at any ψ, with
// the buffers kept between calls (no allocation in the point and variable loops).
class TangentSensitivity {
 public:
  TangentSensitivity(const stability::PerturbationModel& pm, const BladeModelSensitivity& s,
                     const std::vector<BaseStateDerivative>& dbase)
      : pm_(pm), s_(s), dbase_(dbase), model_(pm.model()), R_(pm.rows()) {
    const response::ModalBasis& b = model_.basis;
    m_ = b.modes;
    n_ = static_cast<int>(R_.size());
    nv_ = static_cast<int>(s.variables.size());
    const int mr = pm.response_modes();
    if (static_cast<int>(dbase.size()) != nv_ || static_cast<int>(s.basis.size()) != nv_ ||
        static_cast<int>(s.dsection.size()) != nv_ || static_cast<int>(s.element.size()) != nv_)
      throw std::invalid_argument(fmt::format(
          "Floquet sensitivity: {} base-state derivatives for {} design variables", dbase.size(), nv_));
    for (int c = 0; c < nv_; ++c) {
      const auto& d = s.basis[c];
      if (d.dB.size() != b.points.size() || d.dG.size() != b.points.size() ||
          (!d.dB.empty() && d.dB[0].cols() != m_) || d.domega.size() != m_ || d.droot_dw.size() != m_ ||
          d.droot_dv.size() != m_)
        throw std::invalid_argument(
            fmt::format("Floquet sensitivity: the blade-model sensitivity of variable {} is not that of the "
                        "perturbation model's basis ({} modes, {} points)",
                        c, m_, b.points.size()));
      if (s.element[c] < 0 || s.element[c] >= static_cast<int>(model_.sections.size()))
        throw std::invalid_argument(
            fmt::format("Floquet sensitivity: element {} out of range", s.element[c]));
      const auto& H = dbase[c].dharmonics;
      if (H.size() != 0 && (H.rows() != mr || H.cols() != pm.harmonics().cols()))
        throw std::invalid_argument(
            fmt::format("Floquet sensitivity: dharmonics of variable {} is {}x{}, the harmonics {}x{}", c,
                        H.rows(), H.cols(), mr, pm.harmonics().cols()));
    }
    // Tension as in evaluate_blade: T(x) = T_outer[e] + m_e ∫_x^{x_e+1}.
    T_outer_ = response::outer_tension(model_);
    P_.setZero(m_), Pd_ = P_, Pdd_ = P_;
    dP_.assign(nv_, P_), dPd_ = dP_, dPdd_ = dP_;
    Gp_.resize(m_), Gpd_.resize(m_), Gpdd_.resize(m_), dGp_.resize(m_), dGpd_.resize(m_), dGpdd_.resize(m_);
    BR_.resize(kSlots, n_), dBR_.resize(kSlots, n_), BrR_.resize(6, n_), dBrR_.resize(6, n_);
    GpR_.resize(n_), GpdR_.resize(n_), GpddR_.resize(n_), dGpR_.resize(n_), dGpdR_.resize(n_),
        dGpddR_.resize(n_);
    GRR_.resize(n_, n_), dGRR_.resize(n_, n_);
    Jm_.resize(kOut, 3 * n_), dJm_.resize(kOut, 3 * n_);
    Jr_.resize(n_, 3 * n_), dJr_.resize(n_, 3 * n_);
    // The fast path's stacked basis derivatives: rows [dB_1; …; dB_nv] and [dG_1; …; dG_nv] per point.
    dBv_.resize(b.points.size()), dGv_.resize(b.points.size());
    for (std::size_t q = 0; q < b.points.size(); ++q) {
      dBv_[q].resize(kSlots * nv_, m_), dGv_[q].resize(m_ * nv_, m_);
      for (int c = 0; c < nv_; ++c) {
        dBv_[q].middleRows(kSlots * c, kSlots) = s.basis[c].dB[q];
        dGv_[q].middleRows(m_ * c, m_) = s.basis[c].dG[q];
      }
    }
    Q_.resize(m_, 3), dQ_.resize(m_, 3 * nv_);
  }

  int variables() const { return nv_; }

  // The fast path when the stability modes fit the fixed-size Jet, else the reference.
  void at(double psi, PerturbationMatricesSensitivity& out) {
    if (n_ > kStab) return at_reference(psi, out);
    at_fast(psi, out);
  }

  // The previous path: Dual<Jet<25>> on the local inputs, one pass per variable, chained to the
  // stability coordinates as in evaluate_blade.
  void at_reference(double psi, PerturbationMatricesSensitivity& out) {
    const response::ModalBasis& b = model_.basis;
    const int n = n_;
    zero(out);
    base_state(psi);
    const auto& ctl = pm_.controls();
    const std::vector<double>& xe = model_.element_ends;
    for (std::size_t q = 0; q < b.points.size(); ++q) {
      const response::SectionPoint& pt = b.points[q];
      const int pe = pt.element;
      const auto& B = b.B[q];
      const auto& G = b.G[q];
      const double tpm = response::tension_per_mass(model_.rotor, pt.x, xe[pe + 1]);
      const double tension = T_outer_[pe] + model_.sections[pe].mass * tpm;
      const Eigen::Matrix<double, kSlots, 1> sv = B * P_, sd = B * Pd_, sdd = B * Pdd_;
      Gp_.noalias() = G * P_;
      Gpd_.noalias() = G * Pd_;
      Gpdd_.noalias() = G * Pdd_;
      const double uf = -0.5 * P_.dot(Gp_), uf_t = -P_.dot(Gpd_), uf_tt = -(Pd_.dot(Gpd_) + P_.dot(Gpdd_));
      for (int i = 0; i < n; ++i) {
        BR_.col(i) = B.col(R_[i]);
        GpR_[i] = Gp_[R_[i]], GpdR_[i] = Gpd_[R_[i]], GpddR_[i] = Gpdd_[R_[i]];
        for (int j = 0; j < n; ++j) GRR_(i, j) = G(R_[i], R_[j]);
      }
      for (int k = 0; k < 6; ++k) BrR_.row(k) = BR_.row(kRateSlot[k]);
      const double w = pt.weight;
      // One dual pass per variable (a pass with no direction when there are none, for the value).
      for (int c = 0; c < std::max(nv_, 1); ++c) {
        const bool dir = c < nv_;
        Eigen::Matrix<double, kSlots, 1> ds = Eigen::Matrix<double, kSlots, 1>::Zero(), dsd = ds, dsdd = ds;
        double duf = 0.0, duf_t = 0.0, duf_tt = 0.0, dtension = 0.0;
        section::SectionProperties<DualT> sec;
        for (int i = 0; i < kSec; ++i) sec[i] = DualT(JetT(model_.sections[pe][i]));
        response::Controls<DualT> cd{DualT(JetT(ctl[0])), DualT(JetT(ctl[1])), DualT(JetT(ctl[2])),
                                     DualT(JetT(ctl[3])), DualT(JetT(ctl[4]))};
        if (dir) {
          // The direction of the local inputs: s = B p → dB p + B dp, u_f = −½ pᵀGp → ..., (Eq. 8).
          const auto& dB = s_.basis[c].dB[q];
          const auto& dG = s_.basis[c].dG[q];
          const Eigen::VectorXd &dp = dP_[c], &dpd = dPd_[c], &dpdd = dPdd_[c];
          ds.noalias() = dB * P_;
          ds.noalias() += B * dp;
          dsd.noalias() = dB * Pd_;
          dsd.noalias() += B * dpd;
          dsdd.noalias() = dB * Pdd_;
          dsdd.noalias() += B * dpdd;
          dGp_.noalias() = dG * P_;
          dGp_.noalias() += G * dp;
          dGpd_.noalias() = dG * Pd_;
          dGpd_.noalias() += G * dpd;
          dGpdd_.noalias() = dG * Pdd_;
          dGpdd_.noalias() += G * dpdd;
          duf = -0.5 * (dp.dot(Gp_) + P_.dot(dGp_));
          duf_t = -(dp.dot(Gpd_) + P_.dot(dGpd_));
          duf_tt = -(dpd.dot(Gpd_) + Pd_.dot(dGpd_) + dp.dot(Gpdd_) + P_.dot(dGpdd_));
          const int e = s_.element[c];
          const double dm = s_.dsection[c].mass;
          if (e == pe)
            for (int i = 0; i < kSec; ++i) sec[i].d = JetT(s_.dsection[c][i]);
          dtension = e == pe  ? dm * tpm
                     : e > pe ? dm * response::tension_per_mass(model_.rotor, xe[e], xe[e + 1])
                              : 0.0;
          for (int k = 0; k < kControls; ++k) cd_at(cd, k).d = JetT(dbase_[c].dcontrols[k]);
        }
        response::LocalState<DualT> st;
        for (int k = 0; k < kSlots; ++k) st.s[k] = DualT(JetT(sv[k], k), JetT(ds[k]));
        DualT* rates[6] = {&st.u_t, &st.v_t, &st.dv_t, &st.w_t, &st.dw_t, &st.phi_t};
        DualT* accs[6] = {&st.u_tt, &st.v_tt, &st.dv_tt, &st.w_tt, &st.dw_tt, &st.phi_tt};
        for (int k = 0; k < 6; ++k) {
          *rates[k] = DualT(JetT(sd[kRateSlot[k]], kSlots + k), JetT(dsd[kRateSlot[k]]));
          *accs[k] = DualT(JetT(sdd[kRateSlot[k]], kSlots + 6 + k), JetT(dsdd[kRateSlot[k]]));
        }
        st.uf = DualT(JetT(uf, 22), JetT(duf));
        st.uf_t = DualT(JetT(uf_t, 23), JetT(duf_t));
        st.uf_tt = DualT(JetT(uf_tt, 24), JetT(duf_tt));
        const response::LocalOutput<DualT> o = response::section_loads_at_tension<DualT, DualT>(
            pt, sec, model_.rotor, model_.aero, st, cd, psi, DualT(JetT(tension), JetT(dtension)));
        Eigen::Matrix<double, kOut, 1> val, dval;
        for (int k = 0; k < kSlots; ++k) {
          val[k] = o.g[k].a.a, Jl_.row(k) = o.g[k].a.v.transpose();
          dval[k] = o.g[k].d.a, dJl_.row(k) = o.g[k].d.v.transpose();
        }
        val[kSlots] = o.axial_load.a.a, Jl_.row(kSlots) = o.axial_load.a.v.transpose();
        dval[kSlots] = o.axial_load.d.a, dJl_.row(kSlots) = o.axial_load.d.v.transpose();
        const double Nx = val[kSlots];
        const auto c_uf = Jl_.col(22), c_uft = Jl_.col(23), c_uftt = Jl_.col(24);
        if (c == 0) {
          // The tangent itself, the stability rows and columns of evaluate_blade's chain rule.
          chain(Jl_, BR_, BrR_, GpR_, GpdR_, GpddR_, Jm_);
          Jr_.noalias() = BR_.transpose().lazyProduct(Jm_.topRows(kSlots));
          Jr_.noalias() += GpR_ * Jm_.row(kSlots);
          out.value.K += w * (Jr_.leftCols(n) + Nx * GRR_);
          out.value.C += w * Jr_.middleCols(n, n);
          out.value.M += w * Jr_.rightCols(n);
        }
        if (!dir) continue;
        // d(Jm): dJl through the fixed map, plus Jl through the change of the map (dB, d(Gp), ...).
        const auto& dB = s_.basis[c].dB[q];
        const auto& dG = s_.basis[c].dG[q];
        for (int i = 0; i < n; ++i) {
          dBR_.col(i) = dB.col(R_[i]);
          dGpR_[i] = dGp_[R_[i]], dGpdR_[i] = dGpd_[R_[i]], dGpddR_[i] = dGpdd_[R_[i]];
          for (int j = 0; j < n; ++j) dGRR_(i, j) = dG(R_[i], R_[j]);
        }
        for (int k = 0; k < 6; ++k) dBrR_.row(k) = dBR_.row(kRateSlot[k]);
        chain(dJl_, BR_, BrR_, GpR_, GpdR_, GpddR_, dJm_);
        auto dJp = dJm_.leftCols(n), dJv = dJm_.middleCols(n, n), dJa = dJm_.rightCols(n);
        dJp.noalias() += Jl_.leftCols(kSlots).lazyProduct(dBR_);
        dJp.noalias() -= c_uf * dGpR_.transpose() + c_uft * dGpdR_.transpose() + c_uftt * dGpddR_.transpose();
        dJv.noalias() += Jl_.middleCols(kSlots, 6).lazyProduct(dBrR_);
        dJv.noalias() -= c_uft * dGpR_.transpose() + 2.0 * c_uftt * dGpdR_.transpose();
        dJa.noalias() += Jl_.middleCols(kSlots + 6, 6).lazyProduct(dBrR_);
        dJa.noalias() -= c_uftt * dGpR_.transpose();
        // d(Bᵀ Jm + Gp Jm_N) and d(N_x G).
        dJr_.noalias() = dBR_.transpose().lazyProduct(Jm_.topRows(kSlots));
        dJr_.noalias() += BR_.transpose().lazyProduct(dJm_.topRows(kSlots));
        dJr_.noalias() += dGpR_ * Jm_.row(kSlots);
        dJr_.noalias() += GpR_ * dJm_.row(kSlots);
        auto& d = out.d[c];
        d.K += w * (dJr_.leftCols(n) + dval[kSlots] * GRR_ + Nx * dGRR_);
        d.C += w * dJr_.middleCols(n, n);
        d.M += w * dJr_.rightCols(n);
      }
    }
    add_root_and_damping(out);
  }

 private:
  void zero(PerturbationMatricesSensitivity& out) const {
    const int n = n_;
    auto z = [n](stability::PerturbationMatrices& x) {
      x.M.setZero(n, n), x.C.setZero(n, n), x.K.setZero(n, n);
    };
    z(out.value);
    out.d.resize(nv_);
    for (auto& d : out.d) z(d);
  }

  // Base state and its change (Eq. 8): harmonic_state is linear in the harmonics; the extra
  // stability modes carry no base state.
  void base_state(double psi) {
    const int mr = pm_.response_modes();
    response::harmonic_state(pm_.harmonics(), psi, p_, pd_, pdd_);
    P_.head(mr) = p_, Pd_.head(mr) = pd_, Pdd_.head(mr) = pdd_;
    for (int c = 0; c < nv_; ++c) {
      if (dbase_[c].dharmonics.size() == 0) continue;
      response::harmonic_state(dbase_[c].dharmonics, psi, p_, pd_, pdd_);
      dP_[c].head(mr) = p_, dPd_[c].head(mr) = pd_, dPdd_[c].head(mr) = pdd_;
    }
  }

  // Root springs and lag damper (articulated) through the root rows, modal damping 2 ζ ω.
  void add_root_and_damping(PerturbationMatricesSensitivity& out) const {
    const response::ModalBasis& b = model_.basis;
    const int n = n_;
    const auto &rw = b.root_dw, &rv = b.root_dv;
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) {
        const int a = R_[i], c = R_[j];
        if (model_.articulated) {
          out.value.K(i, j) += model_.flap_spring * rw[a] * rw[c] + model_.lag_spring * rv[a] * rv[c];
          out.value.C(i, j) += model_.lag_damper * rv[a] * rv[c];
          for (int v = 0; v < nv_; ++v) {
            const auto& db = s_.basis[v];
            out.d[v].K(i, j) += model_.flap_spring * (db.droot_dw[a] * rw[c] + rw[a] * db.droot_dw[c]) +
                                model_.lag_spring * (db.droot_dv[a] * rv[c] + rv[a] * db.droot_dv[c]);
            out.d[v].C(i, j) += model_.lag_damper * (db.droot_dv[a] * rv[c] + rv[a] * db.droot_dv[c]);
          }
        }
      }
    if (model_.structural_damping > 0.0)
      for (int i = 0; i < n; ++i) {
        out.value.C(i, i) += 2.0 * model_.structural_damping * b.omega[R_[i]];
        for (int v = 0; v < nv_; ++v)
          out.d[v].C(i, i) += 2.0 * model_.structural_damping * s_.basis[v].domega[R_[i]];
      }
  }

  // The design direction of one variable at one spanwise point (Eq. 8): the local inputs' change
  // and the change of their map to the stability coordinates (dB, dG).
  struct PointDirection {
    SlotVec ds, dsd, dsdd;
    Slot6 dBR;
    Vec6 dGpR, dGpdR, dGpddR;
    Mat6 dGRR;
    double duf = 0.0, duf_t = 0.0, duf_tt = 0.0, dtension = 0.0;
    bool own = false;  // the variable's element is the point's: the section properties move
  };

  // The base state at one spanwise point and its map to the stability coordinates (zero padded).
  struct PointBase {
    int q = 0, element = 0;
    double w = 0.0, tension = 0.0, uf = 0.0, uf_t = 0.0, uf_tt = 0.0;
    SlotVec sv, sd, sdd;
    Slot6 BR;
    Vec6 GpR, GpdR, GpddR;
    Mat6 GRR;
  };

  void at_fast(double psi, PerturbationMatricesSensitivity& out) {
    const response::ModalBasis& b = model_.basis;
    const int n = n_;
    zero(out);
    base_state(psi);
    const std::vector<double>& xe = model_.element_ends;
    for (auto& x : val_) x.setZero();
    dblk_.resize(nv_);
    for (auto& d : dblk_)
      for (auto& x : d) x.setZero();
    dir_.resize(nv_);
    Q_.col(0) = P_, Q_.col(1) = Pd_, Q_.col(2) = Pdd_;
    for (int c = 0; c < nv_; ++c)
      dQ_.col(c) = dP_[c], dQ_.col(nv_ + c) = dPd_[c], dQ_.col(2 * nv_ + c) = dPdd_[c];
    PointBase& pb = pb_;
    pb.BR.setZero(), pb.GpR.setZero(), pb.GpdR.setZero(), pb.GpddR.setZero(), pb.GRR.setZero();
    for (std::size_t q = 0; q < b.points.size(); ++q) {
      const response::SectionPoint& pt = b.points[q];
      const int pe = pt.element;
      const auto& B = b.B[q];
      const auto& G = b.G[q];
      const double tpm = response::tension_per_mass(model_.rotor, pt.x, xe[pe + 1]);
      pb.q = static_cast<int>(q), pb.element = pe, pb.w = pt.weight;
      pb.tension = T_outer_[pe] + model_.sections[pe].mass * tpm;
      pb.sv.noalias() = B * P_, pb.sd.noalias() = B * Pd_, pb.sdd.noalias() = B * Pdd_;
      Gp_.noalias() = G * P_;
      Gpd_.noalias() = G * Pd_;
      Gpdd_.noalias() = G * Pdd_;
      pb.uf = -0.5 * P_.dot(Gp_), pb.uf_t = -P_.dot(Gpd_), pb.uf_tt = -(Pd_.dot(Gpd_) + P_.dot(Gpdd_));
      for (int i = 0; i < n; ++i) {
        pb.BR.col(i) = B.col(R_[i]);
        pb.GpR[i] = Gp_[R_[i]], pb.GpdR[i] = Gpd_[R_[i]], pb.GpddR[i] = Gpdd_[R_[i]];
        for (int j = 0; j < n; ++j) pb.GRR(i, j) = G(R_[i], R_[j]);
      }
      // dB p, B dp, dG p, G dp of all variables in four products (rows of dB_c, dG_c stacked).
      DBQ_.noalias() = dBv_[q] * Q_;
      BdQ_.noalias() = B * dQ_;
      DGQ_.noalias() = dGv_[q] * Q_;
      GdQ_.noalias() = G * dQ_;
      const int m = m_, nv = nv_;
      for (int c = 0; c < nv_; ++c) {
        // s = B p → dB p + B dp, u_f = −½ pᵀGp → −½ (dpᵀGp + pᵀ(dG p + G dp)), ... (Eq. 8).
        PointDirection& dr = dir_[c];
        const auto& dB = s_.basis[c].dB[q];
        const auto& dG = s_.basis[c].dG[q];
        const Eigen::VectorXd &dp = dP_[c], &dpd = dPd_[c];
        dr.ds = DBQ_.block<kSlots, 1>(kSlots * c, 0) + BdQ_.col(c);
        dr.dsd = DBQ_.block<kSlots, 1>(kSlots * c, 1) + BdQ_.col(nv + c);
        dr.dsdd = DBQ_.block<kSlots, 1>(kSlots * c, 2) + BdQ_.col(2 * nv + c);
        dGp_ = DGQ_.block(m * c, 0, m, 1) + GdQ_.col(c);
        dGpd_ = DGQ_.block(m * c, 1, m, 1) + GdQ_.col(nv + c);
        dGpdd_ = DGQ_.block(m * c, 2, m, 1) + GdQ_.col(2 * nv + c);
        dr.duf = -0.5 * (dp.dot(Gp_) + P_.dot(dGp_));
        dr.duf_t = -(dp.dot(Gpd_) + P_.dot(dGpd_));
        dr.duf_tt = -(dpd.dot(Gpd_) + Pd_.dot(dGpd_) + dp.dot(Gpdd_) + P_.dot(dGpdd_));
        dr.dBR.setZero(), dr.dGpR.setZero(), dr.dGpdR.setZero(), dr.dGpddR.setZero(), dr.dGRR.setZero();
        for (int i = 0; i < n; ++i) {
          dr.dBR.col(i) = dB.col(R_[i]);
          dr.dGpR[i] = dGp_[R_[i]], dr.dGpdR[i] = dGpd_[R_[i]], dr.dGpddR[i] = dGpdd_[R_[i]];
          for (int j = 0; j < n; ++j) dr.dGRR(i, j) = dG(R_[i], R_[j]);
        }
        const int e = s_.element[c];
        const double dm = s_.dsection[c].mass;
        dr.own = e == pe;
        dr.dtension = e == pe  ? dm * tpm
                      : e > pe ? dm * response::tension_per_mass(model_.rotor, xe[e], xe[e + 1])
                               : 0.0;
      }
      // Batches of up to 30 variables (five elements' six), the last rounded up to 4, 8, 16 or 30
      // directions (a pass costs about two directions more than its directions; 30 takes ~0.9 MB of
      // stack through section_loads, 15 half, ~7 % slower); a pass with none for the value alone.
      if (nv_ == 0) pass<1>(pt, psi, 0, 0);
      for (int c0 = 0; c0 < nv_;) {
        const int r = nv_ - c0;
        const int k = r > 16 ? 30 : r > 8 ? 16 : r > 4 ? 8 : 4;
        const int count = std::min(k, r);
        if (k == 30) pass<30>(pt, psi, c0, count);
        if (k == 16) pass<16>(pt, psi, c0, count);
        if (k == 8) pass<8>(pt, psi, c0, count);
        if (k == 4) pass<4>(pt, psi, c0, count);
        c0 += count;
      }
    }
    for (int x = 0; x < 3; ++x) {
      auto& v = x == 0 ? out.value.K : x == 1 ? out.value.C : out.value.M;
      v = val_[x].topLeftCorner(n, n);
      for (int c = 0; c < nv_; ++c) {
        auto& d = x == 0 ? out.d[c].K : x == 1 ? out.d[c].C : out.d[c].M;
        d = dblk_[c][x].topLeftCorner(n, n);
      }
    }
    add_root_and_damping(out);
  }

  // One MultiDual<Jet> pass at the point of pb_ for the variables [c0, c0 + count): the Jet parts
  // are ∂(g, N_x)/∂(δp, δṗ, δp̈) directly (s = B(p + δp), u_f = −½ (p + δp)ᵀG(p + δp), ...), the
  // dual parts their design derivatives; r = Σ w [Bᵀ g + (G p) N_x] gives K, C, M (Eq. 11).
  template <int K>
  void pass(const response::SectionPoint& pt, double psi, int c0, int count) {
    using MD = MultiDual<JetS, K>;
    const PointBase& pb = pb_;
    const int pe = pb.element;
    const auto& ctl = pm_.controls();
    // Jet parts of the seeded inputs: value v, derivatives rows of the map on the three blocks.
    auto seeded = [](double v, const auto& r0, const auto& r1, const auto& r2) {
      JetS j(v);
      j.v.template segment<kStab>(0) = r0;
      j.v.template segment<kStab>(kStab) = r1;
      j.v.template segment<kStab>(2 * kStab) = r2;
      return j;
    };
    const Vec6 z = Vec6::Zero();
    response::LocalState<MD> st;
    MD* rates[6] = {&st.u_t, &st.v_t, &st.dv_t, &st.w_t, &st.dw_t, &st.phi_t};
    MD* accs[6] = {&st.u_tt, &st.v_tt, &st.dv_tt, &st.w_tt, &st.dw_tt, &st.phi_tt};
    for (int k = 0; k < kSlots; ++k) st.s[k] = MD(seeded(pb.sv[k], pb.BR.row(k).transpose(), z, z));
    for (int k = 0; k < 6; ++k) {
      const int r = kRateSlot[k];
      *rates[k] = MD(seeded(pb.sd[r], z, pb.BR.row(r).transpose(), z));
      *accs[k] = MD(seeded(pb.sdd[r], z, z, pb.BR.row(r).transpose()));
    }
    // u_f = −½ pᵀGp, u̇_f = −pᵀGṗ, ü_f = −(ṗᵀGṗ + pᵀGp̈) in p + δp, ṗ + δṗ, p̈ + δp̈.
    st.uf = MD(seeded(pb.uf, -pb.GpR, z, z));
    st.uf_t = MD(seeded(pb.uf_t, -pb.GpdR, -pb.GpR, z));
    st.uf_tt = MD(seeded(pb.uf_tt, -pb.GpddR, -2.0 * pb.GpdR, -pb.GpR));
    section::SectionProperties<MD> sec;
    for (int i = 0; i < kSec; ++i) sec[i] = MD(JetS(model_.sections[pe][i]));
    response::Controls<MD> cd{MD(JetS(ctl[0])), MD(JetS(ctl[1])), MD(JetS(ctl[2])), MD(JetS(ctl[3])),
                              MD(JetS(ctl[4]))};
    MD* cds[kControls] = {&cd.theta0, &cd.theta1c, &cd.theta1s, &cd.lambda, &cd.alpha_s};
    MD tension{JetS(pb.tension)};
    for (int j = 0; j < count; ++j) {
      const int c = c0 + j;
      const PointDirection& dr = dir_[c];
      for (int k = 0; k < kSlots; ++k)
        st.s[k].set_direction(j, seeded(dr.ds[k], dr.dBR.row(k).transpose(), z, z));
      for (int k = 0; k < 6; ++k) {
        const int r = kRateSlot[k];
        rates[k]->set_direction(j, seeded(dr.dsd[r], z, dr.dBR.row(r).transpose(), z));
        accs[k]->set_direction(j, seeded(dr.dsdd[r], z, z, dr.dBR.row(r).transpose()));
      }
      st.uf.set_direction(j, seeded(dr.duf, -dr.dGpR, z, z));
      st.uf_t.set_direction(j, seeded(dr.duf_t, -dr.dGpdR, -dr.dGpR, z));
      st.uf_tt.set_direction(j, seeded(dr.duf_tt, -dr.dGpddR, -2.0 * dr.dGpdR, -dr.dGpR));
      if (dr.own)
        for (int i = 0; i < kSec; ++i) sec[i].set_direction(j, JetS(s_.dsection[c][i]));
      for (int k = 0; k < kControls; ++k) cds[k]->set_direction(j, JetS(dbase_[c].dcontrols[k]));
      tension.set_direction(j, JetS(dr.dtension));
    }
    const response::LocalOutput<MD> o =
        response::section_loads_at_tension<MD, MD>(pt, sec, model_.rotor, model_.aero, st, cd, psi, tension);
    Eigen::Matrix<double, kSlots, kJs> Jg, dJg;
    for (int k = 0; k < kSlots; ++k) Jg.row(k) = o.g[k].a.v.transpose();
    const Eigen::Matrix<double, 1, kJs> JN = o.axial_load.a.v.transpose();
    const double Nx = o.axial_load.a.a, w = pb.w;
    Eigen::Matrix<double, kStab, kJs> Jr;
    if (c0 == 0) {
      Jr.noalias() = pb.BR.transpose().lazyProduct(Jg);
      Jr.noalias() += pb.GpR.lazyProduct(JN);
      val_[0] += w * (Jr.template leftCols<kStab>() + Nx * pb.GRR);
      val_[1] += w * Jr.template middleCols<kStab>(kStab);
      val_[2] += w * Jr.template rightCols<kStab>();
    }
    for (int j = 0; j < count; ++j) {
      const int c = c0 + j;
      const PointDirection& dr = dir_[c];
      for (int k = 0; k < kSlots; ++k) dJg.row(k) = o.g[k].dv.col(j).transpose();
      const double dNx = o.axial_load.da[j];
      // d(Bᵀ g + Gp N_x) and d(N_x G).
      Jr.noalias() = dr.dBR.transpose().lazyProduct(Jg);
      Jr.noalias() += pb.BR.transpose().lazyProduct(dJg);
      Jr.noalias() += dr.dGpR.lazyProduct(JN);
      Jr.noalias() += pb.GpR.lazyProduct(o.axial_load.dv.col(j).transpose());
      Blocks& d = dblk_[c];
      d[0] += w * (Jr.template leftCols<kStab>() + dNx * pb.GRR + Nx * dr.dGRR);
      d[1] += w * Jr.template middleCols<kStab>(kStab);
      d[2] += w * Jr.template rightCols<kStab>();
    }
  }

  static DualT& cd_at(response::Controls<DualT>& c, int k) {
    DualT* all[kControls] = {&c.theta0, &c.theta1c, &c.theta1s, &c.lambda, &c.alpha_s};
    return *all[k];
  }

  // Jm = ∂(g, N_x)/∂(p, ṗ, p̈) on the stability columns, from the local Jacobian (evaluate_blade):
  // s = B p, rates and accelerations through the rows of B, u_f = −½ pᵀGp, u̇_f = −pᵀGṗ,
  // ü_f = −(ṗᵀGṗ + pᵀGp̈).
  static void chain(const LocalJac& J, const SlotRows& BR, const RateRows& BrR, const Eigen::VectorXd& GpR,
                    const Eigen::VectorXd& GpdR, const Eigen::VectorXd& GpddR,
                    Eigen::Matrix<double, kOut, Eigen::Dynamic>& Jm) {
    const int n = static_cast<int>(BR.cols());
    const auto c_uf = J.col(22), c_uft = J.col(23), c_uftt = J.col(24);
    Jm.leftCols(n).noalias() = J.leftCols(kSlots).lazyProduct(BR);
    Jm.leftCols(n).noalias() -=
        c_uf * GpR.transpose() + c_uft * GpdR.transpose() + c_uftt * GpddR.transpose();
    Jm.middleCols(n, n).noalias() = J.middleCols(kSlots, 6).lazyProduct(BrR);
    Jm.middleCols(n, n).noalias() -= c_uft * GpR.transpose() + 2.0 * c_uftt * GpdR.transpose();
    Jm.rightCols(n).noalias() = J.middleCols(kSlots + 6, 6).lazyProduct(BrR);
    Jm.rightCols(n).noalias() -= c_uftt * GpR.transpose();
  }

  const stability::PerturbationModel& pm_;
  const BladeModelSensitivity& s_;
  const std::vector<BaseStateDerivative>& dbase_;
  const response::BladeModel& model_;
  const std::vector<int>& R_;
  int m_ = 0, n_ = 0, nv_ = 0;
  std::vector<double> T_outer_;
  Eigen::VectorXd p_, pd_, pdd_, P_, Pd_, Pdd_;
  std::vector<Eigen::VectorXd> dP_, dPd_, dPdd_;
  Eigen::VectorXd Gp_, Gpd_, Gpdd_, dGp_, dGpd_, dGpdd_;
  SlotRows BR_, dBR_;
  RateRows BrR_, dBrR_;
  Eigen::VectorXd GpR_, GpdR_, GpddR_, dGpR_, dGpdR_, dGpddR_;
  Eigen::MatrixXd GRR_, dGRR_;
  LocalJac Jl_, dJl_;
  Eigen::Matrix<double, kOut, Eigen::Dynamic> Jm_, dJm_;
  Eigen::MatrixXd Jr_, dJr_;
  // The fast path's work space.
  Blocks val_;
  std::vector<Blocks> dblk_;
  std::vector<PointDirection> dir_;
  std::vector<Eigen::MatrixXd> dBv_, dGv_;
  Eigen::MatrixXd Q_, dQ_, DBQ_, BdQ_, DGQ_, GdQ_;
  PointBase pb_;
};

PerturbationMatricesSensitivity matrices(const stability::PerturbationModel& pm,
                                         const BladeModelSensitivity& s,
                                         const std::vector<BaseStateDerivative>& dbase, double psi,
                                         bool reference) {
  TangentSensitivity ts(pm, s, dbase);
  PerturbationMatricesSensitivity out;
  if (reference)
    ts.at_reference(psi, out);
  else
    ts.at(psi, out);
  return out;
}

std::vector<RootSensitivity> roots(const stability::PerturbationModel& pm,
                                   const stability::FloquetResult& floquet, const BladeModelSensitivity& s,
                                   const std::vector<BaseStateDerivative>& dbase, bool reference) {
  const stability::MagnusPropagation& prop = floquet.propagation;
  const int n = pm.size(), nroots = static_cast<int>(floquet.roots.size());
  if (prop.steps.empty() || prop.transition.rows() != 2 * n || floquet.right.rows() != 2 * n ||
      floquet.left.rows() != 2 * n)
    throw std::invalid_argument(fmt::format(
        "Floquet sensitivity: the Floquet result is not that of a {}-mode perturbation model", n));
  TangentSensitivity ts(pm, s, dbase);
  const int nv = ts.variables();
  // Per root: the forward and backward sweeps (once), and the sign of dω in dλ (ω = ±|arg λ|/2π + k).
  std::vector<MultiplierSweep> sweep;
  std::vector<double> wsign(nroots);
  std::vector<RootSensitivity> out(nroots);
  for (int k = 0; k < nroots; ++k) {
    const stability::StabilityRoot& r = floquet.roots[k];
    if (r.eigen_index < 0 || r.eigen_index >= 2 * n)
      throw std::invalid_argument(fmt::format("Floquet sensitivity: root {} has no eigenvector", r.label));
    sweep.push_back(
        multiplier_sweep(prop, floquet.right.col(r.eigen_index), floquet.left.col(r.eigen_index)));
    const double theta = std::abs(std::arg(r.multiplier)) / kTwoPi;
    const double plus = std::abs(r.imag - theta - std::round(r.imag - theta));
    const double minus = std::abs(r.imag + theta - std::round(r.imag + theta));
    wsign[k] = (plus <= minus ? 1.0 : -1.0) * (std::arg(r.multiplier) < 0.0 ? -1.0 : 1.0);
    out[k].label = r.label;
    out[k].dreal.setZero(nv);
    out[k].dimag.setZero(nv);
  }
  if (nv == 0) return out;
  Eigen::MatrixXcd dlambda = Eigen::MatrixXcd::Zero(nroots, nv);
  const auto cg = stability::magnus_gauss_points();
  PerturbationMatricesSensitivity pms;
  std::vector<std::array<Eigen::MatrixXd, 2>> dA(nv);
  Eigen::VectorXcd dEb;
  std::array<Eigen::MatrixXd, 2> Z;
  std::vector<Eigen::MatrixXcd> Zk(nroots);
  for (std::size_t j = 0; j < prop.steps.size(); ++j) {
    const stability::MagnusStep& step = prop.steps[j];
    for (int g = 0; g < 2; ++g) {
      // dA at the Gauss point (Eq. 11): the tangent's blocks and their derivatives, then the state form.
      const double psi = (static_cast<double>(j) + cg[g]) * prop.h;
      if (reference)
        ts.at_reference(psi, pms);
      else
        ts.at(psi, pms);
      const Eigen::MatrixXd& A = g == 0 ? step.A1 : step.A2;
      for (int c = 0; c < nv; ++c)
        dA[c][g] = state_matrix_derivative(pms.value.M, A, pms.d[c].M, pms.d[c].C, pms.d[c].K);
    }
    // dλ_k += a_jᵀ L_exp(Ω_j, dΩ_j) b_j (Eq. 10). With more variables than twice the roots, by the
    // adjoint ⟨a bᵀ, L(Ω, E)⟩ = ⟨L(Ωᵀ, a bᵀ), E⟩: two Fréchet derivatives per step and root (real
    // and imaginary parts of a bᵀ), then one inner product per variable.
    if (!reference && 2 * nroots < nv) {
      const double scale = std::max(step.Omega.cwiseAbs().colwise().sum().maxCoeff(), 1e-300);
      for (int k = 0; k < nroots; ++k) {
        const Eigen::MatrixXcd W = sweep[k].backward[j] * sweep[k].forward[j].transpose();
        for (int part = 0; part < 2; ++part) {
          // W's part scaled to Ω's 1-norm, so that the exponential's scaling follows Ω.
          const Eigen::MatrixXd Wp = part == 0 ? Eigen::MatrixXd(W.real()) : Eigen::MatrixXd(W.imag());
          const double wn = Wp.cwiseAbs().colwise().sum().maxCoeff();
          if (wn == 0.0)
            Z[part].setZero(Wp.rows(), Wp.cols());
          else
            Z[part] = exp_frechet(step.Omega.transpose(), (scale / wn) * Wp).frechet * (wn / scale);
        }
        Zk[k] = Z[0].cast<std::complex<double>>() + std::complex<double>(0.0, 1.0) * Z[1];
      }
      for (int c = 0; c < nv; ++c) {
        const Eigen::MatrixXd dOmega =
            magnus_exponent_derivative(step.A1, step.A2, dA[c][0], dA[c][1], prop.h);
        for (int k = 0; k < nroots; ++k) dlambda(k, c) += Zk[k].cwiseProduct(dOmega).sum();
      }
      continue;
    }
    // Else one Fréchet derivative per step and variable, shared by the roots (multiplier_derivative,
    // with the exponential's derivative not repeated).
    for (int c = 0; c < nv; ++c) {
      const Eigen::MatrixXd dOmega = magnus_exponent_derivative(step.A1, step.A2, dA[c][0], dA[c][1], prop.h);
      const Eigen::MatrixXd dE = exp_frechet(step.Omega, dOmega).frechet;
      for (int k = 0; k < nroots; ++k) {
        dEb.noalias() = dE * sweep[k].forward[j];
        dlambda(k, c) += sweep[k].backward[j].cwiseProduct(dEb).sum();
      }
    }
  }
  for (int k = 0; k < nroots; ++k) {
    const std::complex<double> lambda = floquet.roots[k].multiplier;
    for (int c = 0; c < nv; ++c) {
      out[k].dreal[c] = root_real_part_derivative(lambda, dlambda(k, c));  // Eq. (12), corrected
      out[k].dimag[c] = wsign[k] * (dlambda(k, c) / lambda).imag() / kTwoPi;
    }
  }
  return out;
}

}  // namespace

PerturbationMatricesSensitivity perturbation_matrices_sensitivity(
    const stability::PerturbationModel& pm, const BladeModelSensitivity& s,
    const std::vector<BaseStateDerivative>& dbase, double psi) {
  return matrices(pm, s, dbase, psi, false);
}

std::vector<RootSensitivity> floquet_root_sensitivity(const stability::PerturbationModel& pm,
                                                      const stability::FloquetResult& floquet,
                                                      const BladeModelSensitivity& s,
                                                      const std::vector<BaseStateDerivative>& dbase) {
  return roots(pm, floquet, s, dbase, false);
}

namespace detail {

PerturbationMatricesSensitivity perturbation_matrices_sensitivity_reference(
    const stability::PerturbationModel& pm, const BladeModelSensitivity& s,
    const std::vector<BaseStateDerivative>& dbase, double psi) {
  return matrices(pm, s, dbase, psi, true);
}

std::vector<RootSensitivity> floquet_root_sensitivity_reference(
    const stability::PerturbationModel& pm, const stability::FloquetResult& floquet,
    const BladeModelSensitivity& s, const std::vector<BaseStateDerivative>& dbase) {
  return roots(pm, floquet, s, dbase, true);
}

}  // namespace detail

}  // namespace rotoropt::sensitivity
