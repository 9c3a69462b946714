// The adjoint of the stability-mode tangent blocks (floquet_adjoint.hpp): given weights W_f on
// [K C M] at an azimuth, the gradient of Σ_f ⟨W_f, tangent(ψ)⟩ with respect to the blade model, the
// base harmonics and the controls, by the reverse pass over the Jet (floquet_core.hpp). With the
// Pitt–Peters inflow states also the weights on r_ν and the disk loads' Jacobian, and the gradient
// with respect to the response's inflow unknowns (multiblade_adjoint.hpp).
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <stdexcept>
#include <vector>

#include "rotoropt/response/inflow_equations.hpp"
#include "rotoropt/response/local_inputs.hpp"
#include "rotoropt/response/periodic_response.hpp"
#include "rotoropt/sensitivity/floquet_core.hpp"
#include "rotoropt/sensitivity/model_adjoint.hpp"
#include "rotoropt/stability/floquet.hpp"

namespace rotoropt::sensitivity::tangent_adjoint {

using floquet::kCtlAt;
using floquet::kIn;
using floquet::kOut;
using floquet::kSecAt;
using floquet::kTenAt;
using response::kControls;
using response::kLocal;
using response::kSlots;
inline constexpr int kSec = floquet::kSec;
using InRow = Eigen::Matrix<double, 1, kIn>;

// What one function (α or ω of a root) accumulates.
struct Accumulator {
  BladeModelAdjoint model;
  Eigen::MatrixXd harmonics;
  Eigen::Matrix<double, kControls, 1> controls = Eigen::Matrix<double, kControls, 1>::Zero();
  std::vector<double> tension, tension_own;  // per element: Σ T̄, Σ T̄ ∫_x^{x_e+1}
  Eigen::VectorXd P, Pd, Pdd;                // ∂/∂(p, ṗ, p̈) at the current Magnus point
  Eigen::MatrixXd WK, WC;                    // Σ over the Magnus points (root rows, damping)
  Eigen::VectorXd inflow;                    // with inflow: ∂/∂ the response's 8 inflow unknowns
};

// With the inflow states: the base controls and inflow at the azimuth (as InflowPoint) and the map
// d = ∂(Δλ, λₛ, λ_c)/∂(inflow unknowns) (response::inflow_inputs), 3 × 8.
struct InflowAdjointPoint {
  Eigen::Matrix<double, kControls, 1> controls;
  Eigen::Vector2d inflow_1 = Eigen::Vector2d::Zero();
  Eigen::MatrixXd d;
};

class TangentAdjoint {
 public:
  // `inflow`: the passes with the Pitt–Peters inflow states (at's InflowAdjointPoint and disk weights).
  TangentAdjoint(const stability::PerturbationModel& pm, int functions, bool inflow = false)
      : pm_(pm),
        inflow_(inflow),
        inflow_model_(inflow ? floquet::pitt_peters_model(pm.model()) : response::BladeModel{}),
        model_(inflow ? inflow_model_ : pm.model()),
        R_(pm.rows()) {
    const response::ModalBasis& b = model_.basis;
    m_ = b.modes;
    n_ = static_cast<int>(R_.size());
    const int ne = static_cast<int>(model_.sections.size());
    T_outer_ = response::outer_tension(model_);
    coords_ = 3 * n_ + (inflow_ ? 3 : 0);
    plan_ = floquet::chunk_plan(coords_);
    acc_.resize(functions);
    for (auto& a : acc_) {
      a.model = zero_model_adjoint(model_);
      a.harmonics.setZero(pm.response_modes(), pm.harmonics().cols());
      a.tension.assign(ne, 0.0), a.tension_own.assign(ne, 0.0);
      a.P.setZero(m_), a.Pd = a.P, a.Pdd = a.P;
      a.WK.setZero(n_, n_), a.WC.setZero(n_, n_);
      if (inflow_) a.inflow.setZero(response::kInflowUnknowns);
    }
    P_.setZero(m_), Pd_ = P_, Pdd_ = P_;
    tmp_.resize(m_);
  }

  // Σ_q w ⟨W_f, tangent_q(ψ)⟩ pulled back for every function f (W_f = [W_K W_C W_M], n × 3n). With
  // inflow: W_f = [W_K W_C W_M W_ν] (n × (3n + 3), W_ν on r_ν), Wd_f (2 × (3n + 3)) on the disk loads'
  // Jacobian, and `ip` the controls and inflow there.
  void at(double psi, const std::vector<Eigen::MatrixXd>& W, const std::vector<Eigen::MatrixXd>* Wd = nullptr,
          const InflowAdjointPoint* ip = nullptr) {
    if (inflow_ != (Wd != nullptr && ip != nullptr))
      throw std::invalid_argument(
          "Floquet adjoint: the inflow passes need the disk weights and inflow point");
    const response::ModalBasis& b = model_.basis;
    const int n = n_, mr = pm_.response_modes();
    response::harmonic_state(pm_.harmonics(), psi, p_, pd_, pdd_);
    P_.head(mr) = p_, Pd_.head(mr) = pd_, Pdd_.head(mr) = pdd_;
    for (std::size_t f = 0; f < acc_.size(); ++f) {
      Accumulator& a = acc_[f];
      a.P.setZero(), a.Pd.setZero(), a.Pdd.setZero();
      a.WK += W[f].leftCols(n), a.WC += W[f].middleCols(n, n);
    }
    floquet::PassInput in{&model_, &sp_, &pm_.controls(), psi, nullptr};
    if (inflow_) in.controls = &ip->controls, in.inflow = true, in.inflow_1 = ip->inflow_1;
    const std::size_t nf = acc_.size();
    U_.resize(nf), cN_.resize(nf);
    for (std::size_t q = 0; q < b.points.size(); ++q) {
      floquet::make_stability_point(model_, T_outer_, R_, q, P_, Pd_, Pdd_, sp_);
      if (inflow_) floquet::pad_inflow_columns(sp_.S, coords_);
      // Output weights on (g, N_x) per stability coordinate, and on N_x's value (the G_RR term).
      const double w = sp_.base.pt.weight;
      for (std::size_t f = 0; f < nf; ++f) {
        U_[f].resize(kOut + (inflow_ ? 2 : 0), coords_);
        U_[f].topRows(kSlots).noalias() = w * sp_.BR * W[f];
        U_[f].row(kSlots).noalias() = w * sp_.GpR.transpose() * W[f];
        if (inflow_) U_[f].bottomRows(2) = w * (*Wd)[f];
        cN_[f] = w * W[f].leftCols(n).cwiseProduct(sp_.GRR).sum();
      }
      floquet::tangent_reverse(plan_, in, U_, cN_, rev_);
      for (std::size_t f = 0; f < nf; ++f) {
        if (!inflow_) {
          pull_back(static_cast<int>(q), W[f], rev_.xb[f], rev_.Sb[f], acc_[f]);
          continue;
        }
        // The seeds of the inflow coordinates are constants; λ = u₃ + Δλ, (λₛ, λ_c) of the unknowns.
        Sb_ = rev_.Sb[f].leftCols(3 * n);
        pull_back(static_cast<int>(q), W[f], rev_.xb[f], Sb_, acc_[f]);
        const Eigen::Vector3d nb(rev_.xb[f][kCtlAt + 3], rev_.xb_inflow[f][0], rev_.xb_inflow[f][1]);
        if (ip->d.size() != 0) acc_[f].inflow += ip->d.transpose() * nb;
      }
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
      const Eigen::MatrixXd SK = a.WK + a.WK.transpose(), SC = a.WC + a.WC.transpose();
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
  // Φ = w [⟨W, BRᵀ Jg + GpR JN⟩ + N ⟨W_K, GRR⟩] (Eq. 11) pulled back to the inputs, the maps BR, Gp,
  // GRR, then to B_q, G_q, p, ṗ, p̈, the sections, the tension and the controls. xb = ∂Φ/∂(inputs) and
  // S̄ = ∂Φ/∂S come from the reverse pass (second order and through the seed map).
  void pull_back(int q, const Eigen::MatrixXd& W, const InRow& xb,
                 const Eigen::Matrix<double, kLocal, Eigen::Dynamic>& Sb, Accumulator& a) {
    const response::ModalBasis& b = model_.basis;
    const auto& B = b.B[q];
    const auto& G = b.G[q];
    const response::PointBase& pb = sp_.base;
    const int n = n_, pe = pb.pt.element;
    const double w = pb.pt.weight;
    const floquet::TangentReverse& o = rev_;
    // Output map: ∂Φ/∂BR = w Jg Wᵀ, ∂Φ/∂GpR = w W JNᵀ, ∂Φ/∂GRR = w N W_K; then the seed map's.
    BRb_.noalias() = w * o.Jg * W.transpose();
    gp_.noalias() = w * W * o.JN.transpose();
    gpd_.setZero(n), gpdd_.setZero(n);
    response::add_state_map_adjoint(Sb, BRb_, gp_, gpd_, gpdd_);
    // The local inputs (s = B p, ..., u_f) onto B_q, G_q and the states.
    auto& Bb = a.model.B[q];
    auto& Gb = a.model.G[q];
    response::add_local_input_adjoint(pb, B, xb.head<kLocal>().transpose(), Bb, Gb, a.P, a.Pd, a.Pdd);
    // The maps onto the stability columns.
    for (int i = 0; i < n; ++i) {
      const int ri = R_[i];
      Bb.col(ri) += BRb_.col(i);
      Gb.row(ri) += gp_[i] * P_.transpose() + gpd_[i] * Pd_.transpose() + gpdd_[i] * Pdd_.transpose();
      tmp_ = G.row(ri).transpose();
      a.P += gp_[i] * tmp_, a.Pd += gpd_[i] * tmp_, a.Pdd += gpdd_[i] * tmp_;
      for (int j = 0; j < n; ++j) Gb(ri, R_[j]) += w * o.N * W(i, j);
    }
    for (int i = 0; i < kSec; ++i) a.model.sections[pe][i] += xb[kSecAt + i];
    a.tension[pe] += xb[kTenAt];
    a.tension_own[pe] += xb[kTenAt] * pb.own_tension;
    a.controls += xb.segment<kControls>(kCtlAt).transpose();
  }

  const stability::PerturbationModel& pm_;
  bool inflow_ = false;
  response::BladeModel inflow_model_;
  const response::BladeModel& model_;
  const std::vector<int>& R_;
  int m_ = 0, n_ = 0, coords_ = 0;
  std::vector<double> T_outer_;
  floquet::ChunkPlan plan_;
  std::vector<Accumulator> acc_;
  Eigen::VectorXd p_, pd_, pdd_, P_, Pd_, Pdd_, tmp_, gp_, gpd_, gpdd_;
  // The current point and its passes' outputs; work space of the pull-back.
  floquet::StabilityPoint sp_;
  floquet::TangentReverse rev_;
  std::vector<Eigen::MatrixXd> U_;
  std::vector<double> cN_;
  Eigen::Matrix<double, kSlots, Eigen::Dynamic> BRb_;
  Eigen::Matrix<double, kLocal, Eigen::Dynamic> Sb_;
};

}  // namespace rotoropt::sensitivity::tangent_adjoint
