#include "rotoropt/sensitivity/multiblade_core.hpp"

#include <fmt/format.h>

#include <Eigen/Dense>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "rotoropt/aero/pitt_peters.hpp"
#include "rotoropt/core/dual.hpp"
#include "rotoropt/core/errors.hpp"
#include "rotoropt/response/inflow_equations.hpp"
#include "rotoropt/stability/periodic_interpolation.hpp"

namespace rotoropt::sensitivity::multiblade {

namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;

Eigen::VectorXcd real_solve(const Eigen::PartialPivLU<Eigen::MatrixXd>& lu, const Eigen::VectorXcd& b) {
  const Eigen::VectorXd re = lu.solve(Eigen::VectorXd(b.real())), im = lu.solve(Eigen::VectorXd(b.imag()));
  return re.cast<std::complex<double>>() + std::complex<double>(0.0, 1.0) * im.cast<std::complex<double>>();
}

// The state rows of blade b (p then ṗ) within the 2N (+ n_f) multiblade vector.
Eigen::VectorXcd blade_part(const Eigen::VectorXcd& x, int N, int n, int b) {
  Eigen::VectorXcd out(2 * n);
  out << x.segment(b * n, n), x.segment(N + b * n, n);
  return out;
}

floquet::RootSweep segment_sweep(const Segment& seg, const Eigen::VectorXcd& right,
                                 const Eigen::VectorXcd& left) {
  floquet::RootSweep out;
  const int ns = seg.j1 - seg.j0;
  out.sweep.forward.resize(ns), out.sweep.backward.resize(ns);
  Eigen::VectorXcd b = right;
  for (int j = 0; j < ns; ++j) {
    out.sweep.forward[j] = b;
    b = seg.prop->steps[seg.j0 + j].E * b;
  }
  Eigen::VectorXcd a = left;
  for (int j = ns; j-- > 0;) {
    out.sweep.backward[j] = a;
    a = seg.prop->steps[seg.j0 + j].E.transpose() * a;
  }
  return out;
}

template <class F>
Eigen::MatrixXd interpolate(const Eigen::VectorXd& w, int count, F&& at) {
  Eigen::MatrixXd out = w[0] * at(0);
  for (int i = 1; i < count; ++i) out += w[i] * at(i);
  return out;
}

}  // namespace

SampleBlocks zero_blocks(int n, int nf) {
  SampleBlocks b;
  b.K.setZero(n, n), b.C.setZero(n, n), b.M.setZero(n, n);
  if (nf > 0) {
    b.B_nu.setZero(n, nf), b.F_p.setZero(nf, n), b.F_v.setZero(nf, n), b.F_a.setZero(nf, n);
    b.F_nu.setZero(nf, nf);
  }
  return b;
}

Stage make_stage(const stability::FloquetResult& blade, const stability::MultibladeResult& mb,
                 const stability::FixedFrameStates* fixed, const char* who) {
  Stage st;
  st.blade = &blade;
  st.fixed = fixed && fixed->size() > 0 ? fixed : nullptr;
  st.nb = mb.blades, st.n = static_cast<int>(blade.labels.size()), st.nf = st.fixed ? st.fixed->size() : 0;
  st.period = mb.period;
  const auto bad = [&](const char* what) { throw std::invalid_argument(fmt::format("{}: {}", who, what)); };
  const int N = st.nb * st.n, D = 2 * N + st.nf;
  if (st.nb < 1 || st.n == 0 || blade.samples.empty() || mb.monodromy.rows() != D ||
      static_cast<int>(mb.fixed_labels.size()) != st.nf || mb.right.rows() != D)
    bad("the multiblade result is not that of the blade-frame result and fixed states given");
  if (st.fixed && st.fixed->samples.size() != blade.samples.size())
    bad("the fixed-frame coupling must be given by samples at the blade-frame azimuths");
  if (mb.dense) {
    if (mb.propagation.size() != 1) bad("the dense multiblade result keeps no Magnus steps");
    st.segments.push_back({&mb.propagation[0], 0, static_cast<int>(mb.propagation[0].steps.size()),
                           static_cast<double>(st.nb), 0.0, true, 0});
  } else if (static_cast<int>(mb.propagation.size()) == st.nb) {
    for (int b = 0; b < st.nb; ++b)
      st.segments.push_back({&mb.propagation[b], 0, static_cast<int>(mb.propagation[b].steps.size()),
                             static_cast<double>(st.nb), kTwoPi * b / st.nb, false, b});
  } else {
    if (static_cast<int>(blade.propagation.steps.size()) != st.nb * mb.steps)
      bad("the blade-frame result keeps no Magnus steps");
    for (int b = 0; b < st.nb; ++b)
      st.segments.push_back({&blade.propagation, b * mb.steps, (b + 1) * mb.steps, 1.0, 0.0, false, b});
  }
  if (st.nf > 0) st.mass_lu.compute(st.fixed->mass), st.mass_t.compute(st.fixed->mass.transpose());
  st.vt_lu.compute(mb.right.transpose());
  st.tp_t.compute(stability::multiblade_transform(st.nb, st.n, st.nf, st.period).transpose());
  st.t0 = stability::multiblade_transform(st.nb, st.n, st.nf, 0.0);
  return st;
}

RootSweeps root_sweeps(const Stage& st, const stability::MultibladeResult& mb, int k, const char* who) {
  if (k < 0 || k >= static_cast<int>(mb.roots.size()))
    throw std::invalid_argument(fmt::format("{}: no root {}", who, k));
  const stability::MultibladeRoot& r = mb.roots[k];
  const int idx = r.eigen_index, D = static_cast<int>(mb.multipliers.size()), N = st.nb * st.n, n = st.n;
  RootSweeps out;
  out.mu = mb.multipliers[idx];
  // A repeated multiplier has no derivative (its eigenvectors are not unique): a design point without
  // a gradient, a ConvergenceError as the analysis' own failures are (the optimizer steps back from it).
  for (int j = 0; j < D; ++j)
    if (j != idx && std::abs(mb.multipliers[j] - out.mu) <= 1e-8 * std::abs(out.mu))
      throw ConvergenceError(fmt::format("{}: root {} {} has a repeated multiplier {} (no derivative)", who,
                                         r.label, r.multiblade, out.mu.real()));
  Eigen::VectorXcd e = Eigen::VectorXcd::Zero(D);
  e[idx] = 1.0;
  Eigen::VectorXcd y = st.vt_lu.solve(e);  // row idx of V⁻¹: yᵀ v = 1
  const Eigen::VectorXcd v = mb.right.col(idx);
  if (!y.allFinite() || y.norm() * v.norm() > 1e10)
    throw ConvergenceError(fmt::format("{}: root {} {}: ill-conditioned eigenvector (nearly defective)", who,
                                       r.label, r.multiblade));
  if (st.nb % 2 == 0 && st.nb >= 2)  // D (MB-2) on the differential coordinate
    for (int s = 0; s < 2; ++s) y.segment(s * N + (st.nb - 1) * n, n) *= -1.0;
  const Eigen::VectorXcd left = real_solve(st.tp_t, y);
  const Eigen::VectorXcd right = st.t0.cast<std::complex<double>>() * v;
  out.wsign = r.multiplier == out.mu ? 1.0 : -1.0;  // multiblade.cpp conjugates on the other branch
  for (const Segment& seg : st.segments) {
    if (seg.dense)
      out.segments.push_back(segment_sweep(seg, right, left));
    else
      out.segments.push_back(
          segment_sweep(seg, blade_part(right, N, n, seg.blade), blade_part(left, N, n, seg.blade)));
    out.segments.back().multiplier = out.mu;
    out.segments.back().wsign = out.wsign;
  }
  return out;
}

std::vector<PointBlade> point_blades(const Stage& st, const Segment& seg, int j, int g) {
  const auto cg = stability::magnus_gauss_points();
  const stability::MagnusStep& step = seg.prop->steps[j];
  const double psi = seg.psi0 + (j + cg[g]) * seg.prop->h / seg.scale;
  const Eigen::MatrixXd A = seg.scale * (g == 0 ? step.A1 : step.A2);
  const int nbs = seg.dense ? st.nb : 1, n = st.n, N = nbs * n, nf = seg.dense ? st.nf : 0;
  const int ns = static_cast<int>(st.blade->samples.size());
  std::vector<PointBlade> out(nbs);
  for (int b = 0; b < nbs; ++b) {
    PointBlade& p = out[b];
    const double psi_b = psi + (seg.dense ? kTwoPi * b / st.nb : 0.0);
    p.weights = stability::periodic_interpolation_weights(ns, psi_b);
    const Eigen::MatrixXd M =
        interpolate(p.weights, ns, [&](int i) -> const Eigen::MatrixXd& { return st.blade->samples[i].M; });
    p.M.compute(M);
    p.Mt.compute(M.transpose());
    p.AK = A.block(N + b * n, b * n, n, n);
    p.AC = A.block(N + b * n, N + b * n, n, n);
    if (nf > 0) {
      p.AB = A.block(N + b * n, 2 * N, n, nf);
      p.Fa = interpolate(p.weights, ns,
                         [&](int i) -> const Eigen::MatrixXd& { return st.fixed->samples[i].F_a; });
    }
  }
  return out;
}

Eigen::MatrixXd state_derivative(const Stage& st, const Segment& seg, const std::vector<PointBlade>& pts,
                                 const std::vector<SampleBlocks>& d, const Eigen::MatrixXd& dDf) {
  const int nbs = static_cast<int>(pts.size()), n = st.n, N = nbs * n, nf = seg.dense ? st.nf : 0;
  const int ns = static_cast<int>(d.size());
  Eigen::MatrixXd dA = Eigen::MatrixXd::Zero(2 * N + nf, 2 * N + nf),
                  dG = Eigen::MatrixXd::Zero(nf, 2 * N + nf);
  for (int b = 0; b < nbs; ++b) {
    const PointBlade& p = pts[b];
    const auto at = [&](auto member) {
      return interpolate(p.weights, ns, [&](int i) -> const Eigen::MatrixXd& { return d[i].*member; });
    };
    const Eigen::MatrixXd dM = at(&SampleBlocks::M);
    const Eigen::MatrixXd dAK = -p.M.solve(at(&SampleBlocks::K) + dM * p.AK);
    const Eigen::MatrixXd dAC = -p.M.solve(at(&SampleBlocks::C) + dM * p.AC);
    dA.block(N + b * n, b * n, n, n) = dAK;
    dA.block(N + b * n, N + b * n, n, n) = dAC;
    if (nf == 0) continue;
    const Eigen::MatrixXd dAB = -p.M.solve(at(&SampleBlocks::B_nu) + dM * p.AB);
    dA.block(N + b * n, 2 * N, n, nf) = dAB;
    const Eigen::MatrixXd dFa = at(&SampleBlocks::F_a);
    dG.block(0, b * n, nf, n) += at(&SampleBlocks::F_p) + dFa * p.AK + p.Fa * dAK;
    dG.block(0, N + b * n, nf, n) += at(&SampleBlocks::F_v) + dFa * p.AC + p.Fa * dAC;
    dG.block(0, 2 * N, nf, nf) += at(&SampleBlocks::F_nu) + dFa * p.AB + p.Fa * dAB;
  }
  if (nf > 0) {
    dG.block(0, 2 * N, nf, nf) -= dDf;
    dA.bottomRows(nf) = st.mass_lu.solve(dG);
  }
  return dA;
}

void add_state_adjoint(const Stage& st, const Segment& seg, const std::vector<PointBlade>& pts,
                       const Eigen::MatrixXd& Ab, std::vector<SampleBlocks>& w, Eigen::MatrixXd& Dbar) {
  const int nbs = static_cast<int>(pts.size()), n = st.n, N = nbs * n, nf = seg.dense ? st.nf : 0;
  const int ns = static_cast<int>(st.blade->samples.size());
  if (static_cast<int>(w.size()) != ns) w.assign(ns, zero_blocks(n, st.nf));
  if (Dbar.size() == 0) Dbar.setZero(st.nf, st.nf);
  Eigen::MatrixXd Gb;
  if (nf > 0) Gb = st.mass_t.solve(Eigen::MatrixXd(Ab.bottomRows(nf)));
  for (int b = 0; b < nbs; ++b) {
    const PointBlade& p = pts[b];
    Eigen::MatrixXd AKb = Ab.block(N + b * n, b * n, n, n), ACb = Ab.block(N + b * n, N + b * n, n, n), ABb;
    Eigen::MatrixXd Gp, Gv, Gn, Fab;
    if (nf > 0) {
      ABb = Ab.block(N + b * n, 2 * N, n, nf);
      Gp = Gb.block(0, b * n, nf, n), Gv = Gb.block(0, N + b * n, nf, n), Gn = Gb.block(0, 2 * N, nf, nf);
      Fab = Gp * p.AK.transpose() + Gv * p.AC.transpose() + Gn * p.AB.transpose();
      AKb += p.Fa.transpose() * Gp, ACb += p.Fa.transpose() * Gv, ABb += p.Fa.transpose() * Gn;
    }
    const auto& Mt = p.Mt;
    const Eigen::MatrixXd YK = -Mt.solve(AKb), YC = -Mt.solve(ACb);
    Eigen::MatrixXd Mb = YK * p.AK.transpose() + YC * p.AC.transpose(), YB;
    if (nf > 0) YB = -Mt.solve(ABb), Mb += YB * p.AB.transpose();
    for (int i = 0; i < ns; ++i) {
      const double wi = p.weights[i];
      SampleBlocks& s = w[i];
      s.K += wi * YK, s.C += wi * YC, s.M += wi * Mb;
      if (nf > 0) {
        s.B_nu += wi * YB, s.F_p += wi * Gp, s.F_v += wi * Gv, s.F_a += wi * Fab, s.F_nu += wi * Gn;
      }
    }
  }
  if (nf > 0) Dbar -= Gb.block(0, 2 * N, nf, nf);
}

InflowSample inflow_sample(const stability::PerturbationModel& pm, const stability::InflowBase& base,
                           double psi) {
  const response::BladeModel& model = pm.model();
  const auto& u = pm.controls();
  InflowSample s;
  s.controls = u;
  s.inflow_1 = base.nu.tail<2>();
  s.nu = base.nu;
  if (base.inflow.size() == response::kInflowUnknowns) {
    const response::InflowAt in =
        response::inflow_inputs(response::InflowVector(base.inflow), model.blades, psi);
    s.controls[3] += in.value[0];
    s.inflow_1 = in.value.tail<2>();
    s.nu = Eigen::Vector3d(base.nu[0] + in.value[0], in.value[1], in.value[2]);
    s.d = in.d;
  }
  const double c = aero::pitt_peters::coefficient_per_force(model.aero.solidity, model.aero.lock_number,
                                                            model.aero.cl_alpha, model.blades);
  s.S(0, 0) = c, s.S(1, 1) = c * std::sin(psi), s.S(2, 1) = c * std::cos(psi);
  return s;
}

Eigen::Vector2d flow_rates(const response::BladeModel& model, double as) {
  const aero::AeroModel& a = model.aero;
  if (a.free_stream) return {-a.flight_speed * std::sin(as), a.flight_speed * std::cos(as)};
  const double c = std::cos(as);
  return {0.0, a.advance_ratio / (c * c)};
}

namespace {

using DJ = Dual<Jet<3>>;

Eigen::Matrix3d static_jacobian_dual(double mu, double lf, const Eigen::Vector3d& nu, double dmu, double dlf,
                                     const Eigen::Vector3d& dnu) {
  using J = Jet<3>;
  aero::pitt_peters::Vec3<DJ> nj;
  for (int i = 0; i < 3; ++i) nj[i] = DJ(J(nu[i], i), J(dnu[i]));
  const aero::pitt_peters::Vec3<DJ> s =
      aero::pitt_peters::static_term(DJ(J(mu), J(dmu)), DJ(J(lf), J(dlf)), nj);
  Eigen::Matrix3d out;
  for (int i = 0; i < 3; ++i) out.row(i) = s[i].d.v.transpose();
  return out;
}

}  // namespace

Eigen::Matrix3d static_jacobian_derivative(double mu, double lf, const Eigen::Vector3d& nu, double dmu,
                                           double dlf, const Eigen::Vector3d& dnu) {
  return static_jacobian_dual(mu, lf, nu, dmu, dlf, dnu);
}

Eigen::Matrix<double, 5, 1> static_jacobian_gradient(double mu, double lf, const Eigen::Vector3d& nu,
                                                     const Eigen::Matrix3d& Dbar) {
  Eigen::Matrix<double, 5, 1> g;
  for (int k = 0; k < 5; ++k) {
    Eigen::Vector3d dnu = Eigen::Vector3d::Zero();
    if (k >= 2) dnu[k - 2] = 1.0;
    g[k] = Dbar.cwiseProduct(static_jacobian_dual(mu, lf, nu, k == 0, k == 1, dnu)).sum();
  }
  return g;
}

}  // namespace rotoropt::sensitivity::multiblade
