#include "rotoropt/sensitivity/multiblade_sensitivity.hpp"

#include <fmt/format.h>

#include <array>
#include <complex>
#include <stdexcept>

#include "rotoropt/response/inflow_equations.hpp"
#include "rotoropt/sensitivity/magnus_sensitivity.hpp"
#include "rotoropt/sensitivity/multiblade_core.hpp"
#include "rotoropt/sensitivity/tangent_sensitivity.hpp"
#include "rotoropt/stability/periodic_interpolation.hpp"

namespace rotoropt::sensitivity {

namespace {

using multiblade::SampleBlocks;

// Per variable, per sample: the derivatives of what the multiblade stage reads; and of D̄_f.
struct SampleDerivatives {
  std::vector<std::vector<SampleBlocks>> d;  // [variable][sample]
  std::vector<Eigen::MatrixXd> dDf;          // [variable]
};

SampleDerivatives sample_derivatives(const stability::PerturbationModel& pm, int ns,
                                     const stability::InflowBase* base, const BladeModelSensitivity& s,
                                     const std::vector<BaseStateDerivative>& dbase) {
  const int nv = static_cast<int>(dbase.size()), n = pm.size(), nf = base ? 3 : 0;
  SampleDerivatives out;
  out.d.assign(nv, std::vector<SampleBlocks>(ns));
  out.dDf.assign(nv, Eigen::MatrixXd::Zero(nf, nf));
  TangentSensitivity ts(pm, s, dbase, base != nullptr);
  PerturbationMatricesSensitivity pms;
  InflowTangentSensitivity its;
  std::vector<std::vector<Eigen::Matrix3d>> dDf(nv, std::vector<Eigen::Matrix3d>(ns));
  const Eigen::Vector2d rates =
      base ? multiblade::flow_rates(pm.model(), pm.controls()[4]) : Eigen::Vector2d();
  for (int i = 0; i < ns; ++i) {
    const double psi = stability::sample_azimuth(ns, i);
    if (!base) {
      ts.at(psi, pms);
      for (int c = 0; c < nv; ++c) out.d[c][i] = {pms.d[c].K, pms.d[c].C, pms.d[c].M, {}, {}, {}, {}, {}};
      continue;
    }
    const multiblade::InflowSample smp = multiblade::inflow_sample(pm, *base, psi);
    InflowPoint ip{smp.controls, smp.inflow_1, std::vector<Eigen::Vector3d>(nv, Eigen::Vector3d::Zero())};
    for (int c = 0; c < nv; ++c)
      if (smp.d.size() != 0 && dbase[c].dinflow.size() != 0) {
        if (dbase[c].dinflow.size() != response::kInflowUnknowns)
          throw std::invalid_argument(
              fmt::format("multiblade sensitivity: dinflow of variable {} has {} entries, not 8", c,
                          dbase[c].dinflow.size()));
        ip.dinflow[c] = smp.d * dbase[c].dinflow;
      }
    ts.at(psi, pms, &ip, &its);
    for (int c = 0; c < nv; ++c) {
      const Eigen::MatrixXd& dd = its.ddisk[c];
      out.d[c][i] = {pms.d[c].K,
                     pms.d[c].C,
                     pms.d[c].M,
                     its.dr_nu[c],
                     smp.S * dd.leftCols(n),
                     smp.S * dd.middleCols(n, n),
                     smp.S * dd.middleCols(2 * n, n),
                     smp.S * dd.rightCols(3)};
      const double du4 = dbase[c].dcontrols[4], dlf = rates[1] * du4;
      const Eigen::Vector3d dnu = Eigen::Vector3d(dbase[c].dcontrols[3] - dlf, 0.0, 0.0) + ip.dinflow[c];
      dDf[c][i] =
          multiblade::static_jacobian_derivative(base->mu, base->lambda_f, smp.nu, rates[0] * du4, dlf, dnu);
    }
  }
  if (base)  // D̄_f the mean; F_ν −= (D_f(ψ) − D̄_f)/N_b (stability/dynamic_inflow.cpp)
    for (int c = 0; c < nv; ++c) {
      Eigen::Matrix3d mean = Eigen::Matrix3d::Zero();
      for (int i = 0; i < ns; ++i) mean += dDf[c][i] / ns;
      out.dDf[c] = mean;
      for (int i = 0; i < ns; ++i) out.d[c][i].F_nu -= (dDf[c][i] - mean) / pm.model().blades;
    }
  return out;
}

}  // namespace

std::vector<MultibladeRootSensitivity> multiblade_root_sensitivity(
    const stability::PerturbationModel& pm, const stability::FloquetResult& blade,
    const stability::MultibladeResult& mb, const stability::InflowBase* base,
    const stability::StabilitySettings& settings, const BladeModelSensitivity& s,
    const std::vector<BaseStateDerivative>& dbase) {
  const char* who = "multiblade sensitivity";
  stability::DynamicInflowStages stages;
  if (base) stages = stability::dynamic_inflow_stages(pm, *base, settings);
  const multiblade::Stage st = multiblade::make_stage(blade, mb, base ? &stages.fixed : nullptr, who);
  if ((base != nullptr) != (st.nf > 0))
    throw std::invalid_argument(
        "multiblade sensitivity: the inflow base and the fixed-frame states go together");
  const int nr = static_cast<int>(mb.roots.size()), nv = static_cast<int>(dbase.size());
  std::vector<multiblade::RootSweeps> sweeps;
  std::vector<MultibladeRootSensitivity> out(nr);
  for (int k = 0; k < nr; ++k) {
    sweeps.push_back(multiblade::root_sweeps(st, mb, k, who));
    const auto& r = mb.roots[k];
    out[k].label = r.label, out[k].multiblade = r.multiblade, out[k].harmonic = r.harmonic;
    out[k].dreal.setZero(nv), out[k].dimag.setZero(nv);
  }
  if (nv == 0) return out;
  const int ns = static_cast<int>(blade.samples.size());
  const SampleDerivatives sd = sample_derivatives(pm, ns, base, s, dbase);
  Eigen::MatrixXcd dmu = Eigen::MatrixXcd::Zero(nr, nv);
  std::vector<std::array<Eigen::MatrixXd, 2>> dA(nv);
  Eigen::VectorXcd dEb;
  Eigen::MatrixXd dE;
  for (std::size_t sg = 0; sg < st.segments.size(); ++sg) {
    const multiblade::Segment& seg = st.segments[sg];
    for (int j = seg.j0; j < seg.j1; ++j) {
      const stability::MagnusStep& step = seg.prop->steps[j];
      for (int g = 0; g < 2; ++g) {
        const std::vector<multiblade::PointBlade> pts = multiblade::point_blades(st, seg, j, g);
        for (int c = 0; c < nv; ++c)
          dA[c][g] = multiblade::state_derivative(st, seg, pts, sd.d[c], sd.dDf[c]) / seg.scale;
      }
      ExpFrechetPade frechet(step.Omega);  // shared by the variables' dΩ
      for (int c = 0; c < nv; ++c) {
        const Eigen::MatrixXd dOmega =
            magnus_exponent_derivative(step.A1, step.A2, dA[c][0], dA[c][1], seg.prop->h);
        frechet.frechet(dOmega, dE);
        for (int k = 0; k < nr; ++k) {
          const floquet::RootSweep& rs = sweeps[k].segments[sg];
          dEb.noalias() = dE * rs.sweep.forward[j - seg.j0];
          dmu(k, c) += rs.sweep.backward[j - seg.j0].cwiseProduct(dEb).sum();
        }
      }
    }
  }
  for (int k = 0; k < nr; ++k)
    for (int c = 0; c < nv; ++c) {
      const std::complex<double> q = dmu(k, c) / sweeps[k].mu;
      out[k].dreal[c] = q.real() / mb.period;
      out[k].dimag[c] = sweeps[k].wsign * q.imag() / mb.period;
    }
  return out;
}

}  // namespace rotoropt::sensitivity
