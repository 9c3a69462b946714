#include "rotoropt/sensitivity/direct.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>
#include <optional>
#include <stdexcept>

#include "rotoropt/core/angles.hpp"
#include "rotoropt/core/quadrature.hpp"
#include "rotoropt/response/inflow_equations.hpp"
#include "rotoropt/sensitivity/floquet_sensitivity.hpp"
#include "rotoropt/sensitivity/functions.hpp"
#include "rotoropt/sensitivity/multiblade_sensitivity.hpp"
#include "rotoropt/sensitivity/residual_sensitivity.hpp"
#include "rotoropt/sensitivity/structure_sensitivity.hpp"
#include "rotoropt/sensitivity/trim_rows.hpp"

namespace rotoropt::sensitivity {

namespace {

constexpr double kPi = std::numbers::pi;

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// The response's derivative: modal nodes (modes × nodes per variable) and controls, with the trim
// unknowns in radians.
struct ResponseDerivative {
  std::vector<Eigen::MatrixXd> dnodes;
  Eigen::MatrixXd dcontrols;  // kControls × variables
  Eigen::MatrixXd dtrim;      // trim unknowns × variables
  Eigen::MatrixXd dinflow;    // dynamic inflow: its 8 unknowns × variables (else 0 rows)
};

// Eq. (8): K_t dz/dD = −∂R/∂D, with ∂R/∂D of the coupled residual (response_residual.hpp's weak form and
// the trim equations) at the solution, by one back-substitution per variable with the kept factorization.
ResponseDerivative response_derivative(const pipeline::Problem& problem, const pipeline::Analysis& a,
                                       const BladeModelSensitivity& bs) {
  const response::BladeModel& model = *a.blade;
  const response::PeriodicResponse& r = *a.response;
  const response::TimeMesh& time = r.time;
  const int m = model.basis.modes, nn = time.nodes(), nx = m * nn;
  const int nt = static_cast<int>(r.trim_unknowns.size());
  const int ni = static_cast<int>(r.inflow.size());  // dynamic inflow (inflow_equations.hpp)
  const int nv = static_cast<int>(bs.variables.size());
  if (r.lu.rows() != nx + nt + ni)
    throw std::invalid_argument("direct sensitivities: the analysis kept no tangent (Options::keep_tangent)");
  const Eigen::MatrixXd dtip = tip_w_sensitivity(bs);  // modes × variables
  Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(nx + nt + ni, nv);
  Eigen::MatrixXd dE = Eigen::MatrixXd::Zero(9, nv);   // d(inflow equations)/dD at fixed z (DI-1)
  Eigen::MatrixXd dy8 = Eigen::MatrixXd::Zero(8, nv);  // d(hub mean F, M; β1c, β1s)/dD at fixed z
  const double span = time.span(), L = model.basis.blade_length;
  const GaussRule& rule = gauss_legendre_01(time.gauss);
  Eigen::VectorXd p(m), pd(m), pdd(m);
  for (int j = 0; j < time.elements; ++j)
    for (int g = 0; g < rule.xi.size(); ++g) {
      const double tau = rule.xi[g], w = rule.weight[g] * span, psi = (j + tau) * span;
      const response::LagrangeAt S = response::lagrange_at(time.order, tau);
      p.setZero(), pd.setZero(), pdd.setZero();
      for (int k = 0; k <= time.order; ++k) {
        const auto X = r.nodes.col(time.node(j, k));
        p += S.H[k] * X, pd += S.dH[k] / span * X, pdd += S.ddH[k] / (span * span) * X;
      }
      const response::BladeInputs in = response::blade_inputs_at(r, model.blades, psi);
      const ResidualSensitivity rs =
          residual_sensitivity(model, bs, p, pd, pdd, in.controls, psi, in.inflow_1);
      if (ni > 0) dE += response::inflow_disk_rows(model, r.trim.lambda, r.trim.alpha_s, w, psi) * rs.ddisk;
      // Weak form rows: Σ w H_a (r − p̈); the −ṗ δṗ term does not depend on D.
      for (int k = 0; k <= time.order; ++k) rhs.middleRows(m * time.node(j, k), m) += (w * S.H[k]) * rs.dr;
      dy8.topRows(6) += (model.blades * w / (2.0 * kPi)) * response::hub_rotation(psi) * rs.droot;
      const Eigen::RowVectorXd dtip_p = p.transpose() * dtip / L;
      dy8.row(6) += (w / kPi * std::cos(psi)) * dtip_p;
      dy8.row(7) += (w / kPi * std::sin(psi)) * dtip_p;
    }
  if (nt > 0) rhs.middleRows(nx, nt) = trim_equation_rows(problem, a) * dy8;
  if (ni > 0) {  // the inflow rows; the mean ν₀ row replaces the momentum equation (its trim row is 0)
    rhs.bottomRows(ni) = dE.bottomRows(ni);
    const auto it = std::find(r.trim_unknowns.begin(), r.trim_unknowns.end(), "inflow_ratio");
    if (it != r.trim_unknowns.end()) rhs.row(nx + (it - r.trim_unknowns.begin())) += dE.row(0);
  }
  const Eigen::MatrixXd dz = -r.lu.solve(rhs);
  ResponseDerivative out;
  out.dnodes.reserve(nv);
  for (int c = 0; c < nv; ++c)
    out.dnodes.push_back(Eigen::Map<const Eigen::MatrixXd>(dz.col(c).data(), m, nn));
  out.dtrim = dz.middleRows(nx, nt);
  out.dinflow = dz.bottomRows(ni);
  out.dcontrols = Eigen::MatrixXd::Zero(response::kControls, nv);
  for (int k = 0; k < nt; ++k)
    if (const int ci = control_of(r.trim_unknowns[k]); ci >= 0) out.dcontrols.row(ci) = out.dtrim.row(k);
  return out;
}

// d(cos, sin of the N_b/rev hub loads)/dD by differentiating hub_loads' force summation (Eq. 9): the
// same samples of the response's harmonic content, the root loads' exact Jacobians on the states and
// controls, and their explicit design derivative.
void hub_load_derivative(const response::BladeModel& model, const response::PeriodicResponse& r,
                         const BladeModelSensitivity& bs, const std::vector<Eigen::MatrixXd>& dharmonics,
                         const Eigen::MatrixXd& dcontrols, const Eigen::MatrixXd& dinflow,
                         Eigen::MatrixXd& dcos, Eigen::MatrixXd& dsin) {
  const int Nb = model.blades, m = model.basis.modes;
  const int nv = static_cast<int>(bs.variables.size());
  const bool dynamic = r.inflow.size() == response::kInflowUnknowns;
  Eigen::MatrixXd dctl_at = dcontrols, dnu_at;
  dcos = Eigen::MatrixXd::Zero(6, nv);
  dsin = Eigen::MatrixXd::Zero(6, nv);
  const int n = hubloads::hub_load_samples(r.max_harmonic, Nb);  // as hubloads::hub_loads
  Eigen::VectorXd p, pd, pdd, dp, dpd, dpdd;
  Eigen::MatrixXd dP(m, nv), dPd(m, nv), dPdd(m, nv);
  for (int k = 0; k < n; ++k) {
    const double psi = 2 * kPi * k / n;
    r.harmonic_state_at(psi, p, pd, pdd);
    for (int c = 0; c < nv; ++c) {
      response::harmonic_state(dharmonics[c], psi, dp, dpd, dpdd);
      dP.col(c) = dp, dPd.col(c) = dpd, dPdd.col(c) = dpdd;
    }
    // The blade's inputs at ψ; with dynamic inflow its Δλ, λₛ, λ_c move with the inflow unknowns.
    const response::BladeInputs in = response::blade_inputs_at(r, Nb, psi);
    if (dynamic) {
      const response::InflowAt nu = response::inflow_inputs(response::InflowVector(r.inflow), Nb, psi);
      dctl_at.row(3) = dcontrols.row(3) + nu.d.row(0) * dinflow;
      dnu_at = nu.d.bottomRows<2>() * dinflow;
    }
    const Eigen::MatrixXd droot = root_load_derivative(model, bs, p, pd, pdd, dP, dPd, dPdd, in.controls,
                                                       dctl_at, psi, in.inflow_1, dnu_at);
    const Eigen::MatrixXd dF = response::hub_rotation(psi) * droot;
    dcos += (2.0 * Nb / n * std::cos(Nb * psi)) * dF;
    dsin += (2.0 * Nb / n * std::sin(Nb * psi)) * dF;
  }
}

}  // namespace

Eigen::MatrixXd direct_gradient(const pipeline::Problem& problem, const pipeline::Analysis& a,
                                const std::vector<int>& variables, const std::vector<FunctionId>& functions,
                                std::vector<std::pair<std::string, double>>& timing_s) {
  const int nv = static_cast<int>(variables.size()), nf = static_cast<int>(functions.size());
  const bool need_stability = any_root(functions);
  if (!a.blade || !a.response || !a.hub)
    throw std::invalid_argument("direct sensitivities: the analysis has no periodic response");
  if (need_stability && !a.stability)
    throw std::invalid_argument("direct sensitivities: a Floquet root is asked for, the analysis has none");
  const input::CaseInput& c = problem.input;

  // Structure stage (Eq. 7, mode shapes, Eq. 6/15, Eq. 20-21) and the blade model's derivative.
  auto t0 = Clock::now();
  // The perturbation model's basis (PerturbationModel::model): the response modes, then any stability
  // mode not among them; its mode shapes are differentiated with the response's.
  std::optional<stability::PerturbationModel> pm;
  if (need_stability)
    pm.emplace(*a.blade, a.mesh, a.structure.modes, *a.response, c.analysis.stability_modes);
  const std::vector<int>& shape_modes = pm ? pm->model().basis.index : a.blade->basis.index;
  const StructureSensitivity ss =
      structure_sensitivity(a.mesh, a.section_model, a.design, a.structure,
                            problem.baseline_autorotation_inertia, shape_modes, variables);
  const BladeModelSensitivity bs =
      blade_model_sensitivity(a.mesh, a.section_model, a.design, a.structure, ss, *a.blade, variables);
  timing_s.emplace_back("sensitivity.structure", seconds_since(t0));

  // Periodic response and trim (Eq. 8).
  t0 = Clock::now();
  const ResponseDerivative rd = response_derivative(problem, a, bs);
  const response::PeriodicResponse& r = *a.response;
  const Eigen::MatrixXd P = response::harmonic_projection(r.time, r.max_harmonic);
  std::vector<Eigen::MatrixXd> dharmonics;
  dharmonics.reserve(nv);
  for (int k = 0; k < nv; ++k) dharmonics.push_back(rd.dnodes[k] * P);
  timing_s.emplace_back("sensitivity.response", seconds_since(t0));

  // Hub loads and objective (Eq. 9, Eq. 22).
  t0 = Clock::now();
  Eigen::MatrixXd dcos, dsin;
  hub_load_derivative(*a.blade, r, bs, dharmonics, rd.dcontrols, rd.dinflow, dcos, dsin);
  const hubloads::HubLoads& h = *a.hub;
  Eigen::MatrixXd damp(6, nv);
  for (int i = 0; i < 6; ++i) {
    const double A = h.amplitude_Nb[i];
    damp.row(i) = A > 0.0 ? Eigen::RowVectorXd((h.cos_Nb[i] * dcos.row(i) + h.sin_Nb[i] * dsin.row(i)) / A)
                          : Eigen::RowVectorXd::Zero(nv);
  }
  const double Fn = h.amplitude_Nb.head(3).norm(), Mn = h.amplitude_Nb.tail(3).norm();
  Eigen::RowVectorXd dJ = Eigen::RowVectorXd::Zero(nv);
  if (Fn > 0.0) dJ += h.amplitude_Nb.head(3).transpose() * damp.topRows(3) / Fn;
  if (Mn > 0.0) dJ += h.amplitude_Nb.tail(3).transpose() * damp.bottomRows(3) / Mn;
  timing_s.emplace_back("sensitivity.hub_loads", seconds_since(t0));

  // Floquet roots (Eq. 10-12): the blade frame's, and the multiblade stage's (with the inflow states).
  std::vector<RootSensitivity> roots;
  std::vector<MultibladeRootSensitivity> multiblade_roots;
  if (need_stability) {
    t0 = Clock::now();
    const BladeModelSensitivity bs_pm =
        blade_model_sensitivity(a.mesh, a.section_model, a.design, a.structure, ss, pm->model(), variables);
    std::vector<BaseStateDerivative> dbase(nv);
    for (int k = 0; k < nv; ++k) {
      dbase[k].dharmonics = dharmonics[k];
      dbase[k].dcontrols = rd.dcontrols.col(k);
      if (rd.dinflow.rows() > 0) dbase[k].dinflow = rd.dinflow.col(k);
    }
    const bool blade_frame = std::any_of(functions.begin(), functions.end(), [&](const FunctionId& f) {
      return is_root(f) && !is_multiblade_root(a, f);
    });
    const bool multiblade = std::any_of(functions.begin(), functions.end(),
                                        [&](const FunctionId& f) { return is_multiblade_root(a, f); });
    if (blade_frame) roots = floquet_root_sensitivity(*pm, *a.stability, bs_pm, dbase);
    if (multiblade) {
      if (!a.multiblade)
        throw std::invalid_argument(
            "direct sensitivities: a multiblade root is asked for, the analysis has none");
      const std::optional<stability::InflowBase> base = pipeline::inflow_base_of(a);
      multiblade_roots =
          multiblade_root_sensitivity(*pm, *a.stability, *a.multiblade, base ? &*base : nullptr,
                                      pipeline::stability_settings(c), bs_pm, dbase);
    }
    timing_s.emplace_back("sensitivity.stability", seconds_since(t0));
  }

  // Assemble the rows.
  Eigen::MatrixXd out = Eigen::MatrixXd::Zero(nf, nv);
  for (int f = 0; f < nf; ++f) {
    const FunctionId& id = functions[f];
    switch (id.kind) {
      case FunctionKind::objective:
        out.row(f) = dJ;
        break;
      case FunctionKind::hub_load:
        out.row(f) = damp.row(id.component);
        break;
      case FunctionKind::autorotation:
        for (int k = 0; k < nv; ++k) out(f, k) = ss.dautorotation_ratio[variables[k]];
        break;
      case FunctionKind::trim: {
        const auto it = std::find(r.trim_unknowns.begin(), r.trim_unknowns.end(), trim_name(id.component));
        if (it != r.trim_unknowns.end())
          out.row(f) = kDegreesPerRadian * rd.dtrim.row(it - r.trim_unknowns.begin());
        break;  // a trim input held fixed (wind-tunnel shaft tilt) does not move
      }
      case FunctionKind::frequency: {
        const auto& labels = a.blade->basis.labels;
        const auto it = std::find(labels.begin(), labels.end(), id.label);
        if (it == labels.end())
          throw std::invalid_argument(
              fmt::format("direct sensitivities: unknown function '{}'", function_name(id)));
        const int mode = a.blade->basis.index[it - labels.begin()];
        for (int k = 0; k < nv; ++k) out(f, k) = ss.dfrequency(mode, variables[k]);
        break;
      }
      case FunctionKind::root_damping:
      case FunctionKind::root_frequency: {
        const bool real = id.kind == FunctionKind::root_damping;
        if (is_multiblade_root(a, id)) {
          const stability::MultibladeRoot* root = multiblade_root(a, id);
          if (!root)
            throw std::invalid_argument(
                fmt::format("direct sensitivities: unknown function '{}'", function_name(id)));
          const MultibladeRootSensitivity& rs = multiblade_roots[root - a.multiblade->roots.data()];
          out.row(f) = real ? rs.dreal : rs.dimag;
          break;
        }
        const auto it = std::find_if(roots.begin(), roots.end(),
                                     [&](const RootSensitivity& rt) { return rt.label == id.label; });
        if (it == roots.end())
          throw std::invalid_argument(
              fmt::format("direct sensitivities: unknown function '{}'", function_name(id)));
        out.row(f) = real ? it->dreal : it->dimag;
        break;
      }
    }
  }
  return out;
}

Eigen::MatrixXd direct_gradient(const pipeline::Problem& problem, const pipeline::Analysis& a,
                                const std::vector<int>& variables, const std::vector<std::string>& functions,
                                std::vector<std::pair<std::string, double>>& timing_s) {
  return direct_gradient(problem, a, variables, parse_functions(functions), timing_s);
}

}  // namespace rotoropt::sensitivity
