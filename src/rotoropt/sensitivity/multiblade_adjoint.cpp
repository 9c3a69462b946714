#include "rotoropt/sensitivity/multiblade_adjoint.hpp"

#include <cmath>
#include <complex>
#include <stdexcept>

#include "rotoropt/sensitivity/magnus_sensitivity.hpp"
#include "rotoropt/sensitivity/multiblade_core.hpp"
#include "rotoropt/sensitivity/tangent_adjoint.hpp"
#include "rotoropt/stability/periodic_interpolation.hpp"

namespace rotoropt::sensitivity {

std::vector<MultibladeRootAdjoint> multiblade_root_adjoint(const stability::PerturbationModel& pm,
                                                           const stability::FloquetResult& blade,
                                                           const stability::MultibladeResult& mb,
                                                           const stability::InflowBase* base,
                                                           const stability::StabilitySettings& settings,
                                                           const std::vector<int>& roots) {
  const char* who = "multiblade adjoint";
  stability::DynamicInflowStages stages;
  if (base) stages = stability::dynamic_inflow_stages(pm, *base, settings);
  const multiblade::Stage st = multiblade::make_stage(blade, mb, base ? &stages.fixed : nullptr, who);
  if ((base != nullptr) != (st.nf > 0))
    throw std::invalid_argument("multiblade adjoint: the inflow base and the fixed-frame states go together");
  const int nr = static_cast<int>(roots.size()), nf = 2 * nr, n = st.n;
  const int ns = static_cast<int>(blade.samples.size());
  // Ω̄ per step for α (f = 2k) and ω (2k + 1), pulled back onto the samples (multiblade_core.hpp).
  std::vector<std::vector<multiblade::SampleBlocks>> w(nf);
  std::vector<Eigen::MatrixXd> Dbar(nf);
  const double kc = std::sqrt(3.0) / 12.0;
  std::vector<multiblade::RootSweeps> rs;
  for (int k = 0; k < nr; ++k) rs.push_back(multiblade::root_sweeps(st, mb, roots[k], who));
  std::vector<const floquet::RootSweep*> seg_roots(nr);
  for (std::size_t sg = 0; sg < st.segments.size(); ++sg) {
    const multiblade::Segment& seg = st.segments[sg];
    const double h = seg.prop->h;
    for (int k = 0; k < nr; ++k) seg_roots[k] = &rs[k].segments[sg];
    for (int j = seg.j0; j < seg.j1; ++j) {
      const stability::MagnusStep& step = seg.prop->steps[j];
      // Every root's Z of the step by one batched Fréchet derivative (floquet_core.hpp).
      const std::vector<Eigen::MatrixXcd> Zs =
          floquet::step_frechet_adjoint(step.Omega, seg_roots, j - seg.j0);
      const std::vector<multiblade::PointBlade> p1 = multiblade::point_blades(st, seg, j, 0);
      const std::vector<multiblade::PointBlade> p2 = multiblade::point_blades(st, seg, j, 1);
      for (int k = 0; k < nr; ++k) {
        const Eigen::MatrixXcd Z = Zs[k] * (1.0 / rs[k].mu);
        for (int part = 0; part < 2; ++part) {
          const Eigen::MatrixXd Ob =
              (part == 0 ? Eigen::MatrixXd(Z.real()) : Eigen::MatrixXd(rs[k].wsign * Z.imag())) / mb.period;
          // The Magnus exponent's adjoint (τ form), then A_τ = A_ψ / scale.
          const Eigen::MatrixXd A1b =
              (0.5 * h * Ob + kc * h * h * (step.A2.transpose() * Ob - Ob * step.A2.transpose())) / seg.scale;
          const Eigen::MatrixXd A2b =
              (0.5 * h * Ob + kc * h * h * (Ob * step.A1.transpose() - step.A1.transpose() * Ob)) / seg.scale;
          multiblade::add_state_adjoint(st, seg, p1, A1b, w[2 * k + part], Dbar[2 * k + part]);
          multiblade::add_state_adjoint(st, seg, p2, A2b, w[2 * k + part], Dbar[2 * k + part]);
        }
      }
    }
  }
  // Through the samples' tangents: W = [K̄ C̄ M̄ (B̄_ν)], with inflow the disk weights Sᵀ[F̄_p F̄_v F̄_a F̄_ν]
  // and D_f(ψ_i)'s weight D̄/N + (Σ_k F̄_ν,k / N − F̄_ν,i)/N_b (D̄_f the mean, F_ν −= (D_f − D̄_f)/N_b).
  tangent_adjoint::TangentAdjoint ta(pm, nf, base != nullptr);
  std::vector<Eigen::MatrixXd> Wi(nf), Wd(nf);
  std::vector<Eigen::Matrix3d> Fsum(nf, Eigen::Matrix3d::Zero());
  if (base)
    for (int f = 0; f < nf; ++f)
      for (int i = 0; i < ns; ++i) Fsum[f] += w[f][i].F_nu;
  const int blades = pm.model().blades;
  const Eigen::Vector2d rates =
      base ? multiblade::flow_rates(pm.model(), pm.controls()[4]) : Eigen::Vector2d();
  std::vector<Eigen::Matrix<double, 5, 1>> gflow(nf, Eigen::Matrix<double, 5, 1>::Zero());
  std::vector<Eigen::VectorXd> ginflow(nf, Eigen::VectorXd::Zero(base ? response::kInflowUnknowns : 0));
  for (int i = 0; i < ns; ++i) {
    const double psi = stability::sample_azimuth(ns, i);
    if (!base) {
      for (int f = 0; f < nf; ++f) {
        Wi[f].resize(n, 3 * n);
        Wi[f] << w[f][i].K, w[f][i].C, w[f][i].M;
      }
      ta.at(psi, Wi);
      continue;
    }
    const multiblade::InflowSample smp = multiblade::inflow_sample(pm, *base, psi);
    for (int f = 0; f < nf; ++f) {
      const multiblade::SampleBlocks& b = w[f][i];
      Wi[f].resize(n, 3 * n + 3);
      Wi[f] << b.K, b.C, b.M, b.B_nu;
      Wd[f].resize(2, 3 * n + 3);
      Wd[f] << smp.S.transpose() * b.F_p, smp.S.transpose() * b.F_v, smp.S.transpose() * b.F_a,
          smp.S.transpose() * b.F_nu;
      const Eigen::Matrix3d DfBar = Dbar[f] / ns + (Fsum[f] / ns - b.F_nu) / blades;
      const Eigen::Matrix<double, 5, 1> g =
          multiblade::static_jacobian_gradient(base->mu, base->lambda_f, smp.nu, DfBar);
      // ν(ψ) = (λ − λ_f + Δλ, λₛ, λ_c): μ, λ_f through α_s, ν₀ through λ, all through the unknowns.
      gflow[f][0] += g[0], gflow[f][1] += g[1] - g[2], gflow[f][2] += g[2];
      if (smp.d.size() != 0) ginflow[f] += smp.d.transpose() * g.tail<3>();
    }
    const tangent_adjoint::InflowAdjointPoint ip{smp.controls, smp.inflow_1, smp.d};
    ta.at(psi, Wi, &Wd, &ip);
  }
  ta.finish();
  std::vector<MultibladeRootAdjoint> out(nr);
  auto& acc = ta.accumulators();
  for (int k = 0; k < nr; ++k) {
    const auto& r = mb.roots[roots[k]];
    out[k].label = r.label, out[k].multiblade = r.multiblade, out[k].harmonic = r.harmonic;
    for (int part = 0; part < 2; ++part) {
      auto& a = acc[2 * k + part];
      const int f = 2 * k + part;
      if (base) {
        a.controls[3] += gflow[f][2];
        a.controls[4] += rates[0] * gflow[f][0] + rates[1] * gflow[f][1];
        a.inflow += ginflow[f];
      }
      (part == 0 ? out[k].model_real : out[k].model_imag) = std::move(a.model);
      (part == 0 ? out[k].harmonics_real : out[k].harmonics_imag) = std::move(a.harmonics);
      (part == 0 ? out[k].controls_real : out[k].controls_imag) = a.controls;
      (part == 0 ? out[k].inflow_real : out[k].inflow_imag) = std::move(a.inflow);
    }
  }
  return out;
}

}  // namespace rotoropt::sensitivity
