// The previous implementation of the Floquet-root direct sensitivities, kept as the tests' reference
// (test_floquet_sensitivity.cpp): one Dual<Jet<25>> pass of section_loads per point and variable, on
// the local inputs, chained to the stability coordinates as evaluate_blade chains its Jacobian, and
// one multiplier_derivative per variable and root (no Fréchet adjoint). Independent of the chunked
// MultiDual passes of src/rotoropt/sensitivity/floquet_core.hpp; not used by the program.
#pragma once

#include <algorithm>
#include <array>
#include <complex>
#include <vector>

#include "rotoropt/core/dual.hpp"
#include "rotoropt/core/jet.hpp"
#include "rotoropt/response/local_inputs.hpp"
#include "rotoropt/response/periodic_response.hpp"
#include "rotoropt/sensitivity/floquet_core.hpp"
#include "rotoropt/sensitivity/floquet_sensitivity.hpp"
#include "rotoropt/sensitivity/magnus_sensitivity.hpp"
#include "rotoropt/stability/periodic_interpolation.hpp"

namespace rotoropt::reference {

inline sensitivity::PerturbationMatricesSensitivity perturbation_matrices_sensitivity_reference(
    const stability::PerturbationModel& pm, const sensitivity::BladeModelSensitivity& s,
    const std::vector<sensitivity::BaseStateDerivative>& dbase, double psi) {
  using response::kLocal;
  using response::kSlots;
  using JetT = Jet<kLocal>;
  using DualT = Dual<JetT>;
  constexpr int kSec = section::SectionProperties<double>::size;
  constexpr int kOut = kSlots + 1;
  const response::BladeModel& model = pm.model();
  const response::ModalBasis& b = model.basis;
  const std::vector<int>& R = pm.rows();
  const int m = b.modes, n = static_cast<int>(R.size()), nv = static_cast<int>(s.variables.size());
  const int mr = pm.response_modes();
  sensitivity::PerturbationMatricesSensitivity out;
  auto zero = [n](stability::PerturbationMatrices& x) {
    x.M.setZero(n, n), x.C.setZero(n, n), x.K.setZero(n, n);
  };
  zero(out.value);
  out.d.resize(nv);
  for (auto& d : out.d) zero(d);
  // Base state and its change (Eq. 8).
  Eigen::VectorXd p, pd, pdd, P = Eigen::VectorXd::Zero(m), Pd = P, Pdd = P;
  std::vector<Eigen::VectorXd> dP(nv, P), dPd(nv, P), dPdd(nv, P);
  response::harmonic_state(pm.harmonics(), psi, p, pd, pdd);
  P.head(mr) = p, Pd.head(mr) = pd, Pdd.head(mr) = pdd;
  for (int c = 0; c < nv; ++c)
    if (dbase[c].dharmonics.size() != 0) {
      response::harmonic_state(dbase[c].dharmonics, psi, p, pd, pdd);
      dP[c].head(mr) = p, dPd[c].head(mr) = pd, dPdd[c].head(mr) = pdd;
    }
  const std::vector<double> T_outer = response::outer_tension(model);
  const std::vector<double>& xe = model.element_ends;
  const auto& ctl = pm.controls();
  Eigen::Matrix<double, kSlots, Eigen::Dynamic> BR(kSlots, n), dBR(kSlots, n);
  Eigen::VectorXd GpR(n), GpdR(n), GpddR(n), dGpR(n), dGpdR(n), dGpddR(n);
  Eigen::MatrixXd GRR(n, n), dGRR(n, n), Jm(kOut, 3 * n), dJm(kOut, 3 * n), Jr, dJr;
  Eigen::Matrix<double, 6, Eigen::Dynamic> Brate;
  Eigen::Matrix<double, kOut, kLocal> Jl, dJl;
  response::PointBase pb;
  for (std::size_t q = 0; q < b.points.size(); ++q) {
    response::make_point_base(model, T_outer, q, P, Pd, Pdd, pb);
    const int pe = pb.pt.element;
    const auto& B = b.B[q];
    const auto& G = b.G[q];
    for (int i = 0; i < n; ++i) {
      BR.col(i) = B.col(R[i]);
      GpR[i] = pb.Gp[R[i]], GpdR[i] = pb.Gpd[R[i]], GpddR[i] = pb.Gpdd[R[i]];
      for (int j = 0; j < n; ++j) GRR(i, j) = G(R[i], R[j]);
    }
    const double w = pb.pt.weight;
    for (int c = 0; c < std::max(nv, 1); ++c) {
      const bool dir = c < nv;
      // The direction of the local inputs: s = B p → dB p + B dp, u_f = −½ pᵀGp → ... (Eq. 8).
      response::LocalVector dx = response::LocalVector::Zero();
      Eigen::VectorXd dGp = Eigen::VectorXd::Zero(m), dGpd = dGp, dGpdd = dGp;
      double dtension = 0.0;
      section::SectionProperties<DualT> sec;
      for (int i = 0; i < kSec; ++i) sec[i] = DualT(JetT(model.sections[pe][i]));
      response::Controls<DualT> cd{DualT(JetT(ctl[0])), DualT(JetT(ctl[1])), DualT(JetT(ctl[2])),
                                   DualT(JetT(ctl[3])), DualT(JetT(ctl[4]))};
      if (dir) {
        const auto& dB = s.basis[c].dB[q];
        const auto& dG = s.basis[c].dG[q];
        const Eigen::MatrixXd dBp = dB * P, dBpd = dB * Pd, dBpdd = dB * Pdd;
        dGp = dG * P + G * dP[c], dGpd = dG * Pd + G * dPd[c], dGpdd = dG * Pdd + G * dPdd[c];
        const Eigen::MatrixXd dGp0 = dG * P, dGpd0 = dG * Pd;
        response::set_basis_directions(pb, dBp, dBpd, dBpdd, dGp0, dGpd0, dx);
        response::add_state_directions(pb, B, dP[c], dPd[c], dPdd[c], dx);
        const int e = s.element[c];
        const double dm = s.dsection[c].mass;
        if (e == pe)
          for (int i = 0; i < kSec; ++i) sec[i].d = JetT(s.dsection[c][i]);
        dtension = e == pe  ? dm * pb.own_tension
                   : e > pe ? dm * response::tension_per_mass(model.rotor, xe[e], xe[e + 1])
                            : 0.0;
        DualT* cds[5] = {&cd.theta0, &cd.theta1c, &cd.theta1s, &cd.lambda, &cd.alpha_s};
        for (int k = 0; k < 5; ++k) cds[k]->d = JetT(dbase[c].dcontrols[k]);
      }
      const response::LocalState<DualT> st =
          response::local_state<DualT>([&](int i) { return DualT(JetT(pb.x[i], i), JetT(dx[i])); });
      const response::LocalOutput<DualT> o = response::section_loads_at_tension<DualT, DualT>(
          pb.pt, sec, model.rotor, model.aero, st, cd, psi, DualT(JetT(pb.pt.tension), JetT(dtension)));
      for (int k = 0; k < kSlots; ++k)
        Jl.row(k) = o.g[k].a.v.transpose(), dJl.row(k) = o.g[k].d.v.transpose();
      Jl.row(kSlots) = o.axial_load.a.v.transpose(), dJl.row(kSlots) = o.axial_load.d.v.transpose();
      const double Nx = o.axial_load.a.a, dNx = o.axial_load.d.a;
      response::chain_to_states(Jl, BR, GpR, GpdR, GpddR, Brate, Jm);
      if (c == 0) {
        Jr = BR.transpose() * Jm.topRows(kSlots) + GpR * Jm.row(kSlots);
        out.value.K += w * (Jr.leftCols(n) + Nx * GRR);
        out.value.C += w * Jr.middleCols(n, n);
        out.value.M += w * Jr.rightCols(n);
      }
      if (!dir) continue;
      // d(Jm): dJl through the fixed map, plus Jl through the change of the map (dB, d(Gp), ...).
      const auto& dB = s.basis[c].dB[q];
      const auto& dG = s.basis[c].dG[q];
      for (int i = 0; i < n; ++i) {
        dBR.col(i) = dB.col(R[i]);
        dGpR[i] = dGp[R[i]], dGpdR[i] = dGpd[R[i]], dGpddR[i] = dGpdd[R[i]];
        for (int j = 0; j < n; ++j) dGRR(i, j) = dG(R[i], R[j]);
      }
      response::chain_to_states(dJl, BR, GpR, GpdR, GpddR, Brate, dJm);
      Eigen::MatrixXd Jm2(kOut, 3 * n);
      response::chain_to_states(Jl, dBR, dGpR, dGpdR, dGpddR, Brate, Jm2);  // S is linear in its map
      dJm += Jm2;
      dJr = dBR.transpose() * Jm.topRows(kSlots) + BR.transpose() * dJm.topRows(kSlots) +
            dGpR * Jm.row(kSlots) + GpR * dJm.row(kSlots);
      auto& d = out.d[c];
      d.K += w * (dJr.leftCols(n) + dNx * GRR + Nx * dGRR);
      d.C += w * dJr.middleCols(n, n);
      d.M += w * dJr.rightCols(n);
    }
  }
  // Root springs and lag damper (articulated), modal damping 2 ζ ω.
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      const int a = R[i], c = R[j];
      const auto &rw = b.root_dw, &rv = b.root_dv;
      if (!model.articulated) continue;
      out.value.K(i, j) += model.flap_spring * rw[a] * rw[c] + model.lag_spring * rv[a] * rv[c];
      out.value.C(i, j) += model.lag_damper * rv[a] * rv[c];
      for (int v = 0; v < nv; ++v) {
        const auto& db = s.basis[v];
        out.d[v].K(i, j) += model.flap_spring * (db.droot_dw[a] * rw[c] + rw[a] * db.droot_dw[c]) +
                            model.lag_spring * (db.droot_dv[a] * rv[c] + rv[a] * db.droot_dv[c]);
        out.d[v].C(i, j) += model.lag_damper * (db.droot_dv[a] * rv[c] + rv[a] * db.droot_dv[c]);
      }
    }
  if (model.structural_damping > 0.0)
    for (int i = 0; i < n; ++i) {
      out.value.C(i, i) += 2.0 * model.structural_damping * b.omega[R[i]];
      for (int v = 0; v < nv; ++v)
        out.d[v].C(i, i) += 2.0 * model.structural_damping * s.basis[v].domega[R[i]];
    }
  return out;
}

// dα, dω of every root by one multiplier_derivative per variable (Eq. 10-12).
// dA at every Magnus point of `floquet` (dA[c][j][g]) for each variable c: the derivatives of M, C, K
// at the samples, interpolated to the point as the stability stage interpolates the values
// (stability/periodic_interpolation.hpp), then the state form with the interpolated M.
inline std::vector<std::vector<std::array<Eigen::MatrixXd, 2>>> sampled_state_matrix_derivatives(
    const stability::FloquetResult& floquet,
    const std::vector<sensitivity::PerturbationMatricesSensitivity>& smp) {
  const stability::MagnusPropagation& prop = floquet.propagation;
  const int nv = static_cast<int>(smp.at(0).d.size()), ns = static_cast<int>(smp.size());
  const auto cg = stability::magnus_gauss_points();
  std::vector<std::vector<std::array<Eigen::MatrixXd, 2>>> dA(
      nv, std::vector<std::array<Eigen::MatrixXd, 2>>(prop.steps.size()));
  for (std::size_t j = 0; j < prop.steps.size(); ++j)
    for (int g = 0; g < 2; ++g) {
      const double psi = (static_cast<double>(j) + cg[g]) * prop.h;
      const Eigen::VectorXd w = stability::periodic_interpolation_weights(ns, psi);
      Eigen::MatrixXd M = Eigen::MatrixXd::Zero(smp[0].value.M.rows(), smp[0].value.M.cols());
      for (int i = 0; i < ns; ++i) M += w[i] * floquet.samples[i].M;
      const Eigen::MatrixXd& A = g == 0 ? prop.steps[j].A1 : prop.steps[j].A2;
      for (int c = 0; c < nv; ++c) {
        Eigen::MatrixXd dM = Eigen::MatrixXd::Zero(M.rows(), M.cols()), dC = dM, dK = dM;
        for (int i = 0; i < ns; ++i)
          dM += w[i] * smp[i].d[c].M, dC += w[i] * smp[i].d[c].C, dK += w[i] * smp[i].d[c].K;
        dA[c][j][g] = sensitivity::state_matrix_derivative(M, A, dM, dC, dK);
      }
    }
  return dA;
}

inline std::vector<sensitivity::RootSensitivity> floquet_root_sensitivity_reference(
    const stability::PerturbationModel& pm, const stability::FloquetResult& floquet,
    const sensitivity::BladeModelSensitivity& s, const std::vector<sensitivity::BaseStateDerivative>& dbase) {
  const stability::MagnusPropagation& prop = floquet.propagation;
  const int nv = static_cast<int>(s.variables.size()), ns = static_cast<int>(floquet.samples.size());
  std::vector<sensitivity::PerturbationMatricesSensitivity> smp;
  for (int i = 0; i < ns; ++i)
    smp.push_back(
        perturbation_matrices_sensitivity_reference(pm, s, dbase, stability::sample_azimuth(ns, i)));
  const auto dA = sampled_state_matrix_derivatives(floquet, smp);
  std::vector<sensitivity::RootSensitivity> out;
  for (const stability::StabilityRoot& r : floquet.roots) {
    const sensitivity::MultiplierSweep sw = sensitivity::multiplier_sweep(
        prop, floquet.right.col(r.eigen_index), floquet.left.col(r.eigen_index));
    sensitivity::RootSensitivity rs;
    rs.label = r.label;
    rs.dreal.resize(nv), rs.dimag.resize(nv);
    const double wsign = sensitivity::floquet::branch_sign(r);
    for (int c = 0; c < nv; ++c) {
      const std::complex<double> dl = sensitivity::multiplier_derivative(prop, sw, dA[c]);
      rs.dreal[c] = sensitivity::root_real_part_derivative(r.multiplier, dl);
      rs.dimag[c] = wsign * (dl / r.multiplier).imag() / sensitivity::floquet::kTwoPi;
    }
    out.push_back(std::move(rs));
  }
  return out;
}

}  // namespace rotoropt::reference
