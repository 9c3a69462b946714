// The stability-mode blocks of the exact tangent (M, C, K of the perturbation equations) and their
// directional derivatives along the design variables and their base-state changes (Eq. 8, 11): the
// machinery of floquet_root_sensitivity, shared with the multiblade root sensitivities
// (multiblade_sensitivity.hpp), which also take, with the Pitt–Peters inflow states, the inflow
// coupling r_ν = ∂r_R/∂ν and the disk loads' Jacobians ∂D/∂(p_R, ṗ_R, p̈_R, ν) of
// response::modal_tangent's InflowTangent with their derivatives (three more Jet coordinates, two more
// outputs of the same pass, floquet_core.hpp).
#pragma once

#include <fmt/format.h>

#include <Eigen/Core>
#include <stdexcept>
#include <vector>

#include "rotoropt/response/local_inputs.hpp"
#include "rotoropt/response/periodic_response.hpp"
#include "rotoropt/sensitivity/floquet_core.hpp"
#include "rotoropt/sensitivity/floquet_sensitivity.hpp"

namespace rotoropt::sensitivity {

// The base controls at one azimuth with the inflow states (stability::dynamic_inflow_stages): θ0, θ1c,
// θ1s, λ (with its N_b/rev part), α_s, the first-harmonic inflow (λₛ, λ_c), and per variable the
// inflow's change (dλ, dλₛ, dλ_c) (dλ adds to the variable's dcontrols[3]).
struct InflowPoint {
  Eigen::Matrix<double, response::kControls, 1> controls;
  Eigen::Vector2d inflow_1 = Eigen::Vector2d::Zero();
  std::vector<Eigen::Vector3d> dinflow;
};

// r_ν (n × 3) and the disk loads' Jacobian [∂D/∂p_R ∂D/∂ṗ_R ∂D/∂p̈_R ∂D/∂ν] (2 × (3n + 3)), and their
// derivatives per variable.
struct InflowTangentSensitivity {
  Eigen::MatrixXd r_nu, disk;
  std::vector<Eigen::MatrixXd> dr_nu, ddisk;
};

// The stability-mode blocks of the exact tangent and their directional derivatives at any ψ, with
// the buffers kept between calls (no allocation in the point and variable loops).
class TangentSensitivity {
 public:
  // `inflow`: the passes with the Pitt–Peters inflow states (at's InflowPoint), on the model with
  // pitt_peters inflow (as stability::dynamic_inflow_stages).
  TangentSensitivity(const stability::PerturbationModel& pm, const BladeModelSensitivity& s,
                     const std::vector<BaseStateDerivative>& dbase, bool inflow = false)
      : pm_(pm),
        s_(s),
        dbase_(dbase),
        inflow_(inflow),
        inflow_model_(inflow ? floquet::pitt_peters_model(pm.model()) : response::BladeModel{}),
        model_(inflow ? inflow_model_ : pm.model()),
        R_(pm.rows()) {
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
    T_outer_ = response::outer_tension(model_);
    coords_ = 3 * n_ + (inflow_ ? 3 : 0);
    plan_ = floquet::chunk_plan(coords_);
    P_.setZero(m_), Pd_ = P_, Pdd_ = P_;
    dP_.assign(nv_, P_), dPd_ = dP_, dPdd_ = dP_;
    dGp_.resize(m_), dGpd_.resize(m_), dGpdd_.resize(m_);
    Jr_.resize(n_, coords_);
    dir_.resize(nv_);
    for (auto& d : dir_) d.dGpR.resize(n_), d.dGpdR.resize(n_), d.dGpddR.resize(n_);
    // The stacked basis derivatives: rows [dB_1; …; dB_nv] and [dG_1; …; dG_nv] per point, and their
    // stability columns dB_R, rows and columns dG_RR, which do not depend on ψ (gathered once).
    const std::size_t np = b.points.size();
    dBv_.resize(np), dGv_.resize(np), dBRt_.resize(np), dGRR_.resize(np * nv_);
    for (std::size_t q = 0; q < np; ++q) {
      dBv_[q].resize(response::kSlots * nv_, m_), dGv_[q].resize(m_ * nv_, m_);
      dBRt_[q].resize(n_ * nv_, response::kSlots);
      for (int c = 0; c < nv_; ++c) {
        const auto& dB = s.basis[c].dB[q];
        const auto& dG = s.basis[c].dG[q];
        dBv_[q].middleRows(response::kSlots * c, response::kSlots) = dB;
        dGv_[q].middleRows(m_ * c, m_) = dG;
        auto& dGRR = dGRR_[q * nv_ + c];
        dGRR.resize(n_, n_);
        for (int i = 0; i < n_; ++i) {
          dBRt_[q].row(n_ * c + i) = dB.col(R_[i]).transpose();
          for (int j = 0; j < n_; ++j) dGRR(i, j) = dG(R_[i], R_[j]);
        }
      }
    }
    Q_.resize(m_, 3), dQ_.resize(m_, 3 * nv_);
  }

  int variables() const { return nv_; }

  // M, C, K at ψ and their derivatives (floquet_core.hpp): per spanwise point the design directions
  // of the local inputs and of their map, then the chunked passes, contracted onto the blocks. With
  // inflow (`ip` and `iout` given): the controls, inflow and their changes of `ip`, and r_ν, the disk
  // loads' Jacobians and their derivatives into `iout`.
  void at(double psi, PerturbationMatricesSensitivity& out, const InflowPoint* ip = nullptr,
          InflowTangentSensitivity* iout = nullptr) {
    const response::ModalBasis& b = model_.basis;
    const int n = n_, m = m_, nv = nv_, cw = coords_;
    if (inflow_ != (ip != nullptr && iout != nullptr))
      throw std::invalid_argument("Floquet sensitivity: the inflow passes need the inflow point and output");
    zero(out);
    base_state(psi);
    const std::vector<double>& xe = model_.element_ends;
    val_.setZero(n, cw);
    dH_.setZero(n, cw * nv), dV_.setZero(n * nv, cw), dGpRv_.resize(n * nv);
    if (inflow_) disk_.setZero(2, cw), ddisk_.setZero(2, cw * nv);
    Q_.col(0) = P_, Q_.col(1) = Pd_, Q_.col(2) = Pdd_;
    for (int c = 0; c < nv; ++c)
      dQ_.col(c) = dP_[c], dQ_.col(nv + c) = dPd_[c], dQ_.col(2 * nv + c) = dPdd_[c];
    Din_.resize(response::kLocal, nv);
    floquet::PassInput in{&model_, &sp_, &pm_.controls(), psi, &dir_};
    if (inflow_) in.controls = &ip->controls, in.inflow = true, in.inflow_1 = ip->inflow_1;
    for (std::size_t q = 0; q < b.points.size(); ++q) {
      floquet::make_stability_point(model_, T_outer_, R_, q, P_, Pd_, Pdd_, sp_);
      if (inflow_) floquet::pad_inflow_columns(sp_.S, coords_);
      const response::PointBase& pb = sp_.base;
      const int pe = pb.pt.element;
      const auto& B = b.B[q];
      const auto& G = b.G[q];
      // dB p, dG p of all variables in two products (rows of dB_c, dG_c stacked; three columns, so
      // coefficient-based, no packing of the tall left factor), then the local inputs' directions
      // (Eq. 8) with the state change B dp, ...
      DBQ_.noalias() = dBv_[q].lazyProduct(Q_);
      DGQ_.noalias() = dGv_[q].lazyProduct(Q_);
      GdQ_.noalias() = G * dQ_;
      const Eigen::Map<const Eigen::MatrixXd> ds(DBQ_.col(0).data(), response::kSlots, nv),
          dsd(DBQ_.col(1).data(), response::kSlots, nv), dsdd(DBQ_.col(2).data(), response::kSlots, nv),
          dGp(DGQ_.col(0).data(), m, nv), dGpd(DGQ_.col(1).data(), m, nv);
      response::set_basis_directions(pb, ds, dsd, dsdd, dGp, dGpd, Din_);
      response::add_state_directions(pb, B, dQ_.leftCols(nv), dQ_.middleCols(nv, nv), dQ_.rightCols(nv),
                                     Din_);
      for (int c = 0; c < nv; ++c) {
        floquet::PointDirection& dr = dir_[c];
        dr.dx = Din_.col(c);
        dGp_ = DGQ_.block(m * c, 0, m, 1) + GdQ_.col(c);
        dGpd_ = DGQ_.block(m * c, 1, m, 1) + GdQ_.col(nv + c);
        dGpdd_ = DGQ_.block(m * c, 2, m, 1) + GdQ_.col(2 * nv + c);
        for (int i = 0; i < n; ++i)
          dr.dGpR[i] = dGp_[R_[i]], dr.dGpdR[i] = dGpd_[R_[i]], dr.dGpddR[i] = dGpdd_[R_[i]];
        dGpRv_.segment(n * c, n) = dr.dGpR;
        response::state_map(dBRt_[q].middleRows(n * c, n).transpose(), dr.dGpR, dr.dGpdR, dr.dGpddR, dr.dS);
        if (inflow_) floquet::pad_inflow_columns(dr.dS, coords_);
        const int e = s_.element[c];
        const double dm = s_.dsection[c].mass;
        dr.own = e == pe;
        dr.dsection = s_.dsection[c];
        dr.dcontrols = dbase_[c].dcontrols;
        if (inflow_) dr.dcontrols[3] += ip->dinflow[c][0], dr.dinflow_1 = ip->dinflow[c].tail<2>();
        dr.dtension = e == pe  ? dm * pb.own_tension
                      : e > pe ? dm * response::tension_per_mass(model_.rotor, xe[e], xe[e + 1])
                               : 0.0;
      }
      floquet::tangent_jacobian(plan_, in, nv, tj_);
      // r = Σ w [Bᵀ g + (G p) N_x] gives [K C M] (Eq. 11), and its design derivative.
      const double w = pb.pt.weight, N = tj_.N;
      // The products are n × 10 × 3n: coefficient-based (lazyProduct), no GEMM packing.
      Jr_.noalias() = sp_.BR.transpose().lazyProduct(tj_.Jg);
      Jr_.noalias() += sp_.GpR.lazyProduct(tj_.JN);
      val_ += w * Jr_;
      val_.leftCols(n) += (w * N) * sp_.GRR;
      // Its design derivative for all directions in four products (Eq. 11): the state-map change
      // dB_Rᵀ Jg + dGp_R JN stacked by rows (direction c: rows [n c, n (c + 1))), the output change
      // B_Rᵀ dJg + Gp_R dJN by columns (direction c: columns [3n c, 3n (c + 1))).
      dH_.noalias() += (w * sp_.BR).transpose() * tj_.dJg;
      dH_.noalias() += (w * sp_.GpR) * tj_.dJN;
      dV_.noalias() += dBRt_[q] * (w * tj_.Jg);
      dV_.noalias() += dGpRv_ * (w * tj_.JN);
      for (int c = 0; c < nv; ++c)
        dV_.block(n * c, 0, n, n) += w * (tj_.dN[c] * sp_.GRR + N * dGRR_[q * nv + c]);
      if (inflow_) disk_ += w * tj_.Jd, ddisk_ += w * tj_.dJd;
    }
    out.value.K = val_.leftCols(n), out.value.C = val_.middleCols(n, n),
    out.value.M = val_.middleCols(2 * n, n);
    for (int c = 0; c < nv; ++c) {
      const auto dH = dH_.middleCols(cw * c, cw);
      const auto dV = dV_.middleRows(n * c, n);
      out.d[c].K = dH.leftCols(n) + dV.leftCols(n), out.d[c].C = dH.middleCols(n, n) + dV.middleCols(n, n),
      out.d[c].M = dH.middleCols(2 * n, n) + dV.middleCols(2 * n, n);
    }
    add_root_and_damping(out);
    if (inflow_) {
      iout->r_nu = val_.rightCols(3);
      iout->disk = disk_;
      iout->dr_nu.resize(nv), iout->ddisk.resize(nv);
      for (int c = 0; c < nv; ++c) {
        iout->dr_nu[c] = dH_.middleCols(cw * c + 3 * n, 3) + dV_.block(n * c, 3 * n, n, 3);
        iout->ddisk[c] = ddisk_.middleCols(cw * c, cw);
      }
    }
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

  const stability::PerturbationModel& pm_;
  const BladeModelSensitivity& s_;
  const std::vector<BaseStateDerivative>& dbase_;
  bool inflow_ = false;
  response::BladeModel inflow_model_;
  const response::BladeModel& model_;
  const std::vector<int>& R_;
  int m_ = 0, n_ = 0, nv_ = 0, coords_ = 0;
  std::vector<double> T_outer_;
  floquet::ChunkPlan plan_;
  Eigen::VectorXd p_, pd_, pdd_, P_, Pd_, Pdd_;
  std::vector<Eigen::VectorXd> dP_, dPd_, dPdd_;
  Eigen::VectorXd dGp_, dGpd_, dGpdd_;
  // Work space: the point, the directions, the passes' output, the blocks [K C M] and their derivatives.
  floquet::StabilityPoint sp_;
  std::vector<floquet::PointDirection> dir_;
  floquet::TangentJacobian tj_;
  Eigen::MatrixXd val_, Jr_, dH_, dV_, disk_, ddisk_;
  Eigen::VectorXd dGpRv_;
  // Row-major: the three-column products below are dot products of contiguous rows.
  using RowMajorMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  std::vector<RowMajorMatrix> dBv_, dGv_;
  std::vector<Eigen::Matrix<double, Eigen::Dynamic, response::kSlots>>
      dBRt_;                           // per point, rows [n c, n (c + 1)): dB_Rᵀ
  std::vector<Eigen::MatrixXd> dGRR_;  // [q · nv + c]
  Eigen::MatrixXd Q_, dQ_, DBQ_, DGQ_, GdQ_, Din_;
};

}  // namespace rotoropt::sensitivity
