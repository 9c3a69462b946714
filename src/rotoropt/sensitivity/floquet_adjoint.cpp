#include "rotoropt/sensitivity/floquet_adjoint.hpp"

#include <fmt/format.h>

#include <Eigen/Dense>
#include <array>
#include <cmath>
#include <complex>
#include <stdexcept>

#include "rotoropt/response/local_inputs.hpp"
#include "rotoropt/response/periodic_response.hpp"
#include "rotoropt/sensitivity/floquet_core.hpp"
#include "rotoropt/sensitivity/magnus_sensitivity.hpp"
#include "rotoropt/sensitivity/tangent_adjoint.hpp"
#include "rotoropt/stability/periodic_interpolation.hpp"

namespace rotoropt::sensitivity {

namespace {

using tangent_adjoint::TangentAdjoint;

}  // namespace

std::vector<RootAdjoint> floquet_root_adjoint(const stability::PerturbationModel& pm,
                                              const stability::FloquetResult& floquet,
                                              const std::vector<std::string>& labels) {
  const stability::MagnusPropagation& prop = floquet.propagation;
  const int n = pm.size(), nr = static_cast<int>(labels.size());
  floquet::check_floquet_result(pm, floquet, "Floquet adjoint");
  // Per root: the sweeps, 1/λ and the sign of ω's branch (floquet_core.hpp).
  std::vector<floquet::RootSweep> sweep;
  std::vector<std::complex<double>> inv_lambda(nr);
  for (int k = 0; k < nr; ++k) {
    const stability::StabilityRoot* r = floquet.find(labels[k]);
    if (!r) throw std::invalid_argument(fmt::format("Floquet adjoint: no root {}", labels[k]));
    sweep.push_back(floquet::root_sweep(pm, floquet, *r, "Floquet adjoint"));
    inv_lambda[k] = 1.0 / r->multiplier;
  }
  const int nf = 2 * nr;  // f = 2k: α, 2k + 1: ω
  TangentAdjoint ta(pm, nf);
  // Ω̄ of α and ω per step: Re, ±Im of Z/λ over T, Z = L_exp(Ωᵀ, a bᵀ) (Eq. 10, 12); pulled back through
  // the Magnus points onto the sampled [K C M] (floquet_core.hpp), then through the samples' tangents.
  const std::vector<floquet::MagnusPoint> points = floquet::magnus_points(floquet);
  std::vector<std::vector<Eigen::MatrixXd>> W(nf);
  Eigen::MatrixXd Ob;
  std::vector<const floquet::RootSweep*> roots;
  for (const floquet::RootSweep& r : sweep) roots.push_back(&r);
  for (std::size_t j = 0; j < prop.steps.size(); ++j) {
    const std::vector<Eigen::MatrixXcd> Z = floquet::step_frechet_adjoint(prop.steps[j].Omega, roots, j);
    for (int k = 0; k < nr; ++k) {
      const Eigen::MatrixXcd Zl = Z[k] * inv_lambda[k];
      Ob = Zl.real() / floquet::kTwoPi;
      floquet::add_sample_adjoint<double>(floquet, points, j, Ob, W[2 * k]);
      Ob = sweep[k].wsign * Zl.imag() / floquet::kTwoPi;
      floquet::add_sample_adjoint<double>(floquet, points, j, Ob, W[2 * k + 1]);
    }
  }
  const int ns = static_cast<int>(floquet.samples.size());
  std::vector<Eigen::MatrixXd> Wi(nf);
  for (int i = 0; i < ns; ++i) {
    for (int f = 0; f < nf; ++f) Wi[f] = W[f].empty() ? Eigen::MatrixXd::Zero(n, 3 * n) : W[f][i];
    ta.at(stability::sample_azimuth(ns, i), Wi);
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
