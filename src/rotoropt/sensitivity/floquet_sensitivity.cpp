#include "rotoropt/sensitivity/floquet_sensitivity.hpp"

#include <fmt/format.h>

#include <array>
#include <cmath>
#include <complex>
#include <stdexcept>

#include "rotoropt/response/local_inputs.hpp"
#include "rotoropt/response/periodic_response.hpp"
#include "rotoropt/sensitivity/floquet_core.hpp"
#include "rotoropt/sensitivity/magnus_sensitivity.hpp"
#include "rotoropt/sensitivity/tangent_sensitivity.hpp"
#include "rotoropt/stability/periodic_interpolation.hpp"

namespace rotoropt::sensitivity {

namespace {

using response::kLocal;
using response::kSlots;

std::vector<RootSensitivity> roots(const stability::PerturbationModel& pm,
                                   const stability::FloquetResult& floquet, const BladeModelSensitivity& s,
                                   const std::vector<BaseStateDerivative>& dbase) {
  const stability::MagnusPropagation& prop = floquet.propagation;
  const int nroots = static_cast<int>(floquet.roots.size()), n = pm.size();
  floquet::check_floquet_result(pm, floquet, "Floquet sensitivity");
  TangentSensitivity ts(pm, s, dbase);
  const int nv = ts.variables();
  // Per root: the forward and backward sweeps (once), and the sign of dω in dλ (floquet_core.hpp).
  std::vector<floquet::RootSweep> sweep;
  std::vector<RootSensitivity> out(nroots);
  for (int k = 0; k < nroots; ++k) {
    sweep.push_back(floquet::root_sweep(pm, floquet, floquet.roots[k], "Floquet sensitivity"));
    out[k].label = floquet.roots[k].label;
    out[k].dreal.setZero(nv);
    out[k].dimag.setZero(nv);
  }
  if (nv == 0) return out;
  Eigen::MatrixXcd dlambda = Eigen::MatrixXcd::Zero(nroots, nv);
  // M, C, K and their derivatives at the samples; the Magnus points interpolate them (floquet.hpp).
  const int ns = static_cast<int>(floquet.samples.size());
  const std::vector<floquet::MagnusPoint> points = floquet::magnus_points(floquet);
  std::vector<PerturbationMatricesSensitivity> smp(ns);
  for (int i = 0; i < ns; ++i) ts.at(stability::sample_azimuth(ns, i), smp[i]);
  // With more variables than twice the roots, per root the adjoint ⟨a bᵀ, L(Ω, E)⟩ = ⟨L(Ωᵀ, a bᵀ), E⟩:
  // two Fréchet derivatives per step, pulled back onto the samples' [K C M] (floquet_core.hpp), then
  // one inner product per sample and variable (Eq. 10).
  if (2 * nroots < nv) {
    std::vector<std::vector<Eigen::MatrixXcd>> W(nroots);
    std::vector<const floquet::RootSweep*> rs;
    for (const floquet::RootSweep& r : sweep) rs.push_back(&r);
    for (std::size_t j = 0; j < prop.steps.size(); ++j) {
      const std::vector<Eigen::MatrixXcd> Z = floquet::step_frechet_adjoint(prop.steps[j].Omega, rs, j);
      for (int k = 0; k < nroots; ++k)
        floquet::add_sample_adjoint<std::complex<double>>(floquet, points, j, Z[k], W[k]);
    }
    for (int k = 0; k < nroots; ++k) {
      const std::vector<Eigen::MatrixXcd>& Wk = W[k];
      for (int i = 0; i < ns; ++i) {
        const Eigen::MatrixXd Wr = Wk[i].real(), Wi = Wk[i].imag();
        for (int c = 0; c < nv; ++c) {
          const stability::PerturbationMatrices& d = smp[i].d[c];
          const auto dot = [&](const Eigen::MatrixXd& W) {
            return W.leftCols(n).cwiseProduct(d.K).sum() + W.middleCols(n, n).cwiseProduct(d.C).sum() +
                   W.rightCols(n).cwiseProduct(d.M).sum();
          };
          dlambda(k, c) += std::complex<double>(dot(Wr), dot(Wi));
        }
      }
    }
  } else {
    // Else one Fréchet derivative per step and variable, shared by the roots (multiplier_derivative,
    // with the exponential's derivative not repeated); dA at the Magnus points from the interpolated
    // derivatives of the samples.
    std::vector<std::array<Eigen::MatrixXd, 2>> dA(nv);
    Eigen::VectorXcd dEb;
    Eigen::MatrixXd dE;
    stability::PerturbationMatrices dX;
    for (std::size_t j = 0; j < prop.steps.size(); ++j) {
      const stability::MagnusStep& step = prop.steps[j];
      for (int g = 0; g < 2; ++g) {
        const floquet::MagnusPoint& pt = points[2 * j + g];
        const Eigen::MatrixXd M = pt.lu_Mt.reconstructedMatrix().transpose();
        for (int c = 0; c < nv; ++c) {
          dX.M.setZero(n, n), dX.C.setZero(n, n), dX.K.setZero(n, n);
          for (int i = 0; i < ns; ++i) {
            const double w = pt.weights[i];
            const stability::PerturbationMatrices& d = smp[i].d[c];
            dX.M += w * d.M, dX.C += w * d.C, dX.K += w * d.K;
          }
          dA[c][g] = state_matrix_derivative(M, *pt.A, dX.M, dX.C, dX.K);
        }
      }
      ExpFrechetPade frechet(step.Omega);  // shared by the variables' dΩ
      for (int c = 0; c < nv; ++c) {
        const Eigen::MatrixXd dOmega =
            magnus_exponent_derivative(step.A1, step.A2, dA[c][0], dA[c][1], prop.h);
        frechet.frechet(dOmega, dE);
        for (int k = 0; k < nroots; ++k) {
          dEb.noalias() = dE * sweep[k].sweep.forward[j];
          dlambda(k, c) += sweep[k].sweep.backward[j].cwiseProduct(dEb).sum();
        }
      }
    }
  }
  for (int k = 0; k < nroots; ++k) {
    const std::complex<double> lambda = floquet.roots[k].multiplier;
    for (int c = 0; c < nv; ++c) {
      out[k].dreal[c] = root_real_part_derivative(lambda, dlambda(k, c));  // Eq. (12), corrected
      out[k].dimag[c] = sweep[k].wsign * (dlambda(k, c) / lambda).imag() / floquet::kTwoPi;
    }
  }
  return out;
}

}  // namespace

PerturbationMatricesSensitivity perturbation_matrices_sensitivity(
    const stability::PerturbationModel& pm, const BladeModelSensitivity& s,
    const std::vector<BaseStateDerivative>& dbase, double psi) {
  TangentSensitivity ts(pm, s, dbase);
  PerturbationMatricesSensitivity out;
  ts.at(psi, out);
  return out;
}

std::vector<RootSensitivity> floquet_root_sensitivity(const stability::PerturbationModel& pm,
                                                      const stability::FloquetResult& floquet,
                                                      const BladeModelSensitivity& s,
                                                      const std::vector<BaseStateDerivative>& dbase) {
  return roots(pm, floquet, s, dbase);
}

}  // namespace rotoropt::sensitivity
