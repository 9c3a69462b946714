#include "rotoropt/sensitivity/floquet_core.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "rotoropt/stability/periodic_interpolation.hpp"

namespace rotoropt::sensitivity::floquet {

void check_floquet_result(const stability::PerturbationModel& pm, const stability::FloquetResult& floquet,
                          const char* who) {
  const stability::MagnusPropagation& prop = floquet.propagation;
  const int n = pm.size();
  if (prop.steps.empty() || prop.transition.rows() != 2 * n || floquet.right.rows() != 2 * n ||
      floquet.left.rows() != 2 * n)
    throw std::invalid_argument(
        fmt::format("{}: the Floquet result is not that of a {}-mode perturbation model", who, n));
}

double branch_sign(const stability::StabilityRoot& r) {
  const double theta = std::abs(std::arg(r.multiplier)) / kTwoPi;
  const double plus = std::abs(r.imag - theta - std::round(r.imag - theta));
  const double minus = std::abs(r.imag + theta - std::round(r.imag + theta));
  return (plus <= minus ? 1.0 : -1.0) * (std::arg(r.multiplier) < 0.0 ? -1.0 : 1.0);
}

RootSweep root_sweep(const stability::PerturbationModel& pm, const stability::FloquetResult& floquet,
                     const stability::StabilityRoot& r, const char* who) {
  if (r.eigen_index < 0 || r.eigen_index >= 2 * pm.size())
    throw std::invalid_argument(fmt::format("{}: root {} has no eigenvector", who, r.label));
  RootSweep out;
  out.sweep = multiplier_sweep(floquet.propagation, floquet.right.col(r.eigen_index),
                               floquet.left.col(r.eigen_index));
  out.wsign = branch_sign(r);
  out.multiplier = r.multiplier;
  return out;
}

std::vector<Eigen::MatrixXcd> step_frechet_adjoint(const Eigen::MatrixXd& Omega,
                                                   const std::vector<const RootSweep*>& roots,
                                                   std::size_t j) {
  ExpFrechetPade frechet(Omega.transpose());
  std::vector<Eigen::MatrixXcd> out(roots.size());
  Eigen::MatrixXd Wp, Z[2];
  for (std::size_t r = 0; r < roots.size(); ++r) {
    const Eigen::MatrixXcd ab = roots[r]->sweep.backward[j] * roots[r]->sweep.forward[j].transpose();
    for (int part = 0; part < 2; ++part) {
      Wp = part == 0 ? Eigen::MatrixXd(ab.real()) : Eigen::MatrixXd(ab.imag());
      if ((Wp.array() == 0.0).all())
        Z[part].setZero(Wp.rows(), Wp.cols());
      else
        frechet.frechet(Wp, Z[part]);
    }
    out[r] = Z[0].cast<std::complex<double>>() + std::complex<double>(0.0, 1.0) * Z[1];
  }
  return out;
}

std::vector<MagnusPoint> magnus_points(const stability::FloquetResult& floquet) {
  const stability::MagnusPropagation& prop = floquet.propagation;
  const int ns = static_cast<int>(floquet.samples.size());
  if (ns == 0) throw std::invalid_argument("Floquet sensitivity: the Floquet result has no samples");
  const auto cg = stability::magnus_gauss_points();
  std::vector<MagnusPoint> out(2 * prop.steps.size());
  for (std::size_t j = 0; j < prop.steps.size(); ++j)
    for (int g = 0; g < 2; ++g) {
      MagnusPoint& p = out[2 * j + g];
      p.psi = (static_cast<double>(j) + cg[g]) * prop.h;
      p.weights = stability::periodic_interpolation_weights(ns, p.psi);
      Eigen::MatrixXd M = p.weights[0] * floquet.samples[0].M;
      for (int i = 1; i < ns; ++i) M += p.weights[i] * floquet.samples[i].M;
      p.lu_Mt.compute(M.transpose());
      p.A = g == 0 ? &prop.steps[j].A1 : &prop.steps[j].A2;
    }
  return out;
}

namespace {

Eigen::MatrixXd lu_solve(const Eigen::PartialPivLU<Eigen::MatrixXd>& lu, const Eigen::MatrixXd& b) {
  return lu.solve(b);
}
Eigen::MatrixXcd lu_solve(const Eigen::PartialPivLU<Eigen::MatrixXd>& lu, const Eigen::MatrixXcd& b) {
  const Eigen::MatrixXd re = lu.solve(Eigen::MatrixXd(b.real())), im = lu.solve(Eigen::MatrixXd(b.imag()));
  return re.cast<std::complex<double>>() + std::complex<double>(0.0, 1.0) * im.cast<std::complex<double>>();
}

}  // namespace

template <class Scalar>
void add_sample_adjoint(const stability::FloquetResult& floquet, const std::vector<MagnusPoint>& points,
                        std::size_t step, const MatrixX<Scalar>& Ob, std::vector<MatrixX<Scalar>>& samples) {
  const stability::MagnusPropagation& prop = floquet.propagation;
  const double h = prop.h, kc = std::sqrt(3.0) / 12.0 * h * h;
  const int n = static_cast<int>(Ob.rows()) / 2;
  const std::size_t ns = floquet.samples.size();
  if (samples.size() != ns) samples.assign(ns, MatrixX<Scalar>::Zero(n, 3 * n));
  const Eigen::MatrixXd& A1 = prop.steps[step].A1;
  const Eigen::MatrixXd& A2 = prop.steps[step].A2;
  MatrixX<Scalar> W(n, 3 * n);
  for (int g = 0; g < 2; ++g) {
    const MagnusPoint& pt = points[2 * step + g];
    const MatrixX<Scalar> Ab =
        g == 0 ? MatrixX<Scalar>(0.5 * h * Ob + kc * (A2.transpose() * Ob - Ob * A2.transpose()))
               : MatrixX<Scalar>(0.5 * h * Ob + kc * (Ob * A1.transpose() - A1.transpose() * Ob));
    const MatrixX<Scalar> YK = -lu_solve(pt.lu_Mt, MatrixX<Scalar>(Ab.bottomLeftCorner(n, n)));
    const MatrixX<Scalar> YC = -lu_solve(pt.lu_Mt, MatrixX<Scalar>(Ab.bottomRightCorner(n, n)));
    const Eigen::MatrixXd& A = *pt.A;
    W.leftCols(n) = YK;
    W.middleCols(n, n) = YC;
    W.rightCols(n) = YK * A.bottomLeftCorner(n, n).transpose() + YC * A.bottomRightCorner(n, n).transpose();
    for (std::size_t i = 0; i < ns; ++i) samples[i] += pt.weights[static_cast<int>(i)] * W;
  }
}

template void add_sample_adjoint<double>(const stability::FloquetResult&, const std::vector<MagnusPoint>&,
                                         std::size_t, const MatrixX<double>&, std::vector<MatrixX<double>>&);
template void add_sample_adjoint<std::complex<double>>(const stability::FloquetResult&,
                                                       const std::vector<MagnusPoint>&, std::size_t,
                                                       const MatrixX<std::complex<double>>&,
                                                       std::vector<MatrixX<std::complex<double>>>&);

ChunkPlan chunk_plan(int coordinates) {
  constexpr int kMaxJet = 24;  // the adjoint pass's MultiDual<Jet<24>, 41>: ~8 kB a number
  ChunkPlan plan;
  const int chunks = std::max(1, (coordinates + kMaxJet - 1) / kMaxJet);
  const int per = (coordinates + chunks - 1) / chunks;
  plan.jet = per <= 6 ? 6 : per <= 12 ? 12 : per <= 18 ? 18 : 24;
  for (int c0 = 0; c0 < coordinates; c0 += per) plan.chunks.push_back({c0, std::min(per, coordinates - c0)});
  return plan;
}

void make_stability_point(const response::BladeModel& model, const std::vector<double>& T_outer,
                          const std::vector<int>& R, std::size_t q, const Eigen::VectorXd& p,
                          const Eigen::VectorXd& pd, const Eigen::VectorXd& pdd, StabilityPoint& sp) {
  response::make_point_base(model, T_outer, q, p, pd, pdd, sp.base);
  const auto& B = model.basis.B[q];
  const auto& G = model.basis.G[q];
  const int n = static_cast<int>(R.size());
  sp.BR.resize(kSlots, n), sp.GpR.resize(n), sp.GpdR.resize(n), sp.GpddR.resize(n), sp.GRR.resize(n, n);
  for (int i = 0; i < n; ++i) {
    sp.BR.col(i) = B.col(R[i]);
    sp.GpR[i] = sp.base.Gp[R[i]], sp.GpdR[i] = sp.base.Gpd[R[i]], sp.GpddR[i] = sp.base.Gpdd[R[i]];
    for (int j = 0; j < n; ++j) sp.GRR(i, j) = G(R[i], R[j]);
  }
  response::state_map(sp.BR, sp.GpR, sp.GpdR, sp.GpddR, sp.S);
}

namespace {

template <int L>
void batch(int k, const PassInput& in, Chunk ch, int v0, int count, TangentJacobian& out) {
  switch (k) {
    case 30:
      return tangent_pass<L, 30>(in, ch, v0, count, out);
    case 16:
      return tangent_pass<L, 16>(in, ch, v0, count, out);
    case 8:
      return tangent_pass<L, 8>(in, ch, v0, count, out);
    default:
      return tangent_pass<L, 4>(in, ch, v0, count, out);
  }
}

}  // namespace

void tangent_jacobian(const ChunkPlan& plan, const PassInput& in, int nv, TangentJacobian& out) {
  const int coords = pass_coordinates(in);
  out.Jg.resize(kSlots, coords), out.JN.resize(coords);
  out.dJg.resize(kSlots, coords * nv), out.dJN.resize(coords * nv), out.dN.resize(nv);
  if (in.inflow) out.Jd.resize(2, coords), out.dJd.resize(2, coords * nv);
  auto run = [&](int k, Chunk ch, int v0, int count) {
    switch (plan.jet) {
      case 6:
        return batch<6>(k, in, ch, v0, count, out);
      case 12:
        return batch<12>(k, in, ch, v0, count, out);
      case 18:
        return batch<18>(k, in, ch, v0, count, out);
      default:
        return batch<24>(k, in, ch, v0, count, out);
    }
  };
  // Batches of up to 30 variables (five elements' six), the last rounded up to 4, 8, 16 or 30
  // directions (a pass costs about two directions more than its directions; 30 over Jet<18> takes
  // ~0.9 MB of stack through section_loads); a pass with none for the value alone.
  for (const Chunk& ch : plan.chunks) {
    if (nv == 0) run(4, ch, 0, 0);
    for (int c0 = 0; c0 < nv;) {
      const int r = nv - c0;
      const int k = r > 16 ? 30 : r > 8 ? 16 : r > 4 ? 8 : 4;
      const int count = std::min(k, r);
      run(k, ch, c0, count);
      c0 += count;
    }
  }
}

void tangent_second_order(const ChunkPlan& plan, const PassInput& in, TangentSecondOrder& out) {
  const int coords = 3 * static_cast<int>(in.point->BR.cols());
  out.Jg.resize(kSlots, coords), out.JN.resize(coords);
  out.H.resize(kOut);
  for (auto& h : out.H) h.resize(coords, kIn);
  for (const Chunk& ch : plan.chunks) switch (plan.jet) {
      case 6:
        second_order_pass<6>(in, ch, out);
        break;
      case 12:
        second_order_pass<12>(in, ch, out);
        break;
      case 18:
        second_order_pass<18>(in, ch, out);
        break;
      default:
        second_order_pass<24>(in, ch, out);
        break;
    }
}

void tangent_reverse(const ChunkPlan& plan, const PassInput& in, const std::vector<Eigen::MatrixXd>& U,
                     const std::vector<double>& c, TangentReverse& out) {
  const int coords = pass_coordinates(in);
  const std::size_t nf = U.size();
  out.Jg.resize(kSlots, coords), out.JN.resize(coords);
  out.xb.resize(nf), out.Sb.resize(nf);
  for (std::size_t f = 0; f < nf; ++f) out.xb[f].setZero(), out.Sb[f].resize(kLocal, coords);
  if (in.inflow) {
    out.Jd.resize(2, coords);
    out.xb_inflow.assign(nf, Eigen::Vector2d::Zero());
  }
  bool first = true;
  for (const Chunk& ch : plan.chunks) {
    switch (plan.jet) {
      case 6:
        reverse_pass<6>(in, ch, first, U, c, out);
        break;
      case 12:
        reverse_pass<12>(in, ch, first, U, c, out);
        break;
      case 18:
        reverse_pass<18>(in, ch, first, U, c, out);
        break;
      default:
        reverse_pass<24>(in, ch, first, U, c, out);
        break;
    }
    first = false;
  }
}

}  // namespace rotoropt::sensitivity::floquet
