#include "rotoropt/sensitivity/adjoint.hpp"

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
#include "rotoropt/sensitivity/floquet_adjoint.hpp"
#include "rotoropt/sensitivity/functions.hpp"
#include "rotoropt/sensitivity/multiblade_adjoint.hpp"
#include "rotoropt/sensitivity/residual_sensitivity.hpp"
#include "rotoropt/sensitivity/structure_adjoint.hpp"
#include "rotoropt/sensitivity/trim_rows.hpp"

namespace rotoropt::sensitivity {

namespace {

constexpr double kPi = std::numbers::pi;

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// b(ψ) = [1, cos ψ, sin ψ, …, cos Nψ, sin Nψ] and its two derivatives: p(ψ) = H b(ψ) for the harmonic
// content H of PeriodicResponse::harmonics.
void harmonic_basis(int N, double psi, Eigen::VectorXd& b, Eigen::VectorXd& bd, Eigen::VectorXd& bdd) {
  b.setZero(1 + 2 * N), bd.setZero(1 + 2 * N), bdd.setZero(1 + 2 * N);
  b[0] = 1.0;
  for (int n = 1; n <= N; ++n) {
    const double c = std::cos(n * psi), s = std::sin(n * psi);
    b[2 * n - 1] = c, b[2 * n] = s;
    bd[2 * n - 1] = -n * s, bd[2 * n] = n * c;
    bdd[2 * n - 1] = -n * n * c, bdd[2 * n] = -n * n * s;
  }
}

// The force summation's adjoint (Eq. 9 reversed) for hub-load functions given as linear functionals
// of the N_b/rev cosine and sine parts: f = ĉ_fᵀ d(cos) + ŝ_fᵀ d(sin) (columns of C, S, 6 × functions).
// Adds the explicit model part to `model_adj` and returns ∂f/∂(harmonic content) (per function,
// modes × harmonic columns) and ∂f/∂controls (kControls × functions).
void hub_load_adjoint(const response::BladeModel& model, const response::PeriodicResponse& r,
                      const Eigen::MatrixXd& C, const Eigen::MatrixXd& S,
                      std::vector<BladeModelAdjoint>& model_adj, std::vector<Eigen::MatrixXd>& harmonics_adj,
                      Eigen::MatrixXd& controls_adj, Eigen::MatrixXd& inflow_adj) {
  const int Nb = model.blades, m = model.basis.modes, nf = static_cast<int>(C.cols());
  const int ncols = static_cast<int>(r.harmonics.cols());
  const int ni = static_cast<int>(r.inflow.size());
  harmonics_adj.assign(nf, Eigen::MatrixXd::Zero(m, ncols));
  controls_adj = Eigen::MatrixXd::Zero(response::kControls, nf);
  inflow_adj = Eigen::MatrixXd::Zero(ni, nf);  // dynamic inflow: its unknowns through Δλ, λₛ, λ_c
  const int n = hubloads::hub_load_samples(r.max_harmonic, Nb);  // as hubloads::hub_loads
  const Eigen::MatrixXd mu = Eigen::MatrixXd::Zero(m, nf);
  Eigen::VectorXd p, pd, pdd, b, bd, bdd;
  for (int k = 0; k < n; ++k) {
    const double psi = 2 * kPi * k / n;
    r.harmonic_state_at(psi, p, pd, pdd);
    // dcos += (2 N_b / n) cos(N_b ψ) R(ψ) droot: the root loads' adjoint at this azimuth.
    const Eigen::MatrixXd rho = (2.0 * Nb / n) * response::hub_rotation(psi).transpose() *
                                (std::cos(Nb * psi) * C + std::sin(Nb * psi) * S);
    const response::BladeInputs in = response::blade_inputs_at(r, Nb, psi);
    const StateAdjoint st =
        residual_adjoint(model, p, pd, pdd, in.controls, psi, mu, rho, model_adj, in.inflow_1);
    if (ni > 0) {
      const response::InflowAt nu = response::inflow_inputs(response::InflowVector(r.inflow), Nb, psi);
      inflow_adj.noalias() += nu.d.row(0).transpose() * st.controls.row(3);
      inflow_adj.noalias() += nu.d.bottomRows<2>().transpose() * st.inflow_1;
    }
    harmonic_basis(r.max_harmonic, psi, b, bd, bdd);
    for (int f = 0; f < nf; ++f)
      harmonics_adj[f].noalias() +=
          st.p.col(f) * b.transpose() + st.pd.col(f) * bd.transpose() + st.pdd.col(f) * bdd.transpose();
    controls_adj += st.controls;
  }
}

// A function's explicit dependence on the base state of the Floquet stage: its harmonic content and
// the controls (floquet_adjoint.hpp); empty harmonics: none.
struct StateSeed {
  Eigen::MatrixXd harmonics;  // response modes × harmonic columns
  Eigen::Matrix<double, response::kControls, 1> controls =
      Eigen::Matrix<double, response::kControls, 1>::Zero();
  Eigen::VectorXd inflow;  // dynamic inflow: its 8 unknowns (empty: none)
};

// The response stage's pull-back: per function, ∂f/∂(response blade model) of the explicit part
// (hub loads) minus λᵀ ∂R/∂model, λ from Kₜᵀ λ = ∂f/∂z with ∂f/∂z from the hub loads, the trim
// unknowns and the Floquet roots' base state (`extra`, one per function or empty).
std::vector<BladeModelAdjoint> response_pullback(const pipeline::Problem& problem,
                                                 const pipeline::Analysis& a,
                                                 const std::vector<FunctionId>& functions,
                                                 const std::vector<StateSeed>& extra) {
  if (!a.blade || !a.response || !a.hub)
    throw std::invalid_argument("adjoint sensitivities: the analysis has no periodic response");
  const response::BladeModel& model = *a.blade;
  const response::PeriodicResponse& r = *a.response;
  const response::TimeMesh& time = r.time;
  const int nf = static_cast<int>(functions.size());
  const int m = model.basis.modes, nn = time.nodes(), nx = m * nn;
  const int nt = static_cast<int>(r.trim_unknowns.size());
  const int ni = static_cast<int>(r.inflow.size());  // dynamic inflow (inflow_equations.hpp)
  const int nz = nx + nt + ni;
  if (r.lu.rows() != nz)
    throw std::invalid_argument(
        "adjoint sensitivities: the analysis kept no tangent (Options::keep_tangent)");
  std::vector<BladeModelAdjoint> out(nf, zero_model_adjoint(model));

  // Explicit parts: the hub-load functions as functionals of d(cos), d(sin) of the N_b/rev loads.
  std::vector<int> hub;
  for (int f = 0; f < nf; ++f)
    if (is_hub(functions[f])) hub.push_back(f);
  const hubloads::HubLoads& h = *a.hub;
  const double Fn = h.amplitude_Nb.head(3).norm(), Mn = h.amplitude_Nb.tail(3).norm();
  const int nh = static_cast<int>(hub.size());
  Eigen::MatrixXd C = Eigen::MatrixXd::Zero(6, nh), S = C;
  for (int c = 0; c < nh; ++c) {
    const FunctionId& id = functions[hub[c]];
    if (id.kind == FunctionKind::objective) {  // Eq. (22): J = |F| + |M| of the amplitudes
      for (int i = 0; i < 6; ++i) {
        const double norm = i < 3 ? Fn : Mn;
        if (norm > 0.0) C(i, c) = h.cos_Nb[i] / norm, S(i, c) = h.sin_Nb[i] / norm;
      }
    } else {
      const int i = id.component;
      const double A = h.amplitude_Nb[i];
      if (A > 0.0) C(i, c) = h.cos_Nb[i] / A, S(i, c) = h.sin_Nb[i] / A;
    }
  }
  // ∂f/∂z: the nodes through the harmonic projection (harmonics = nodes P), the trim unknowns through
  // the controls they drive; the trim functions read their unknown (degrees).
  Eigen::MatrixXd gz = Eigen::MatrixXd::Zero(nz, nf);
  std::vector<int> solved;  // functions with a state dependence
  if (nh > 0) {
    std::vector<BladeModelAdjoint> hub_adj(nh, zero_model_adjoint(model));
    std::vector<Eigen::MatrixXd> Hbar;
    Eigen::MatrixXd cbar, xbar;
    hub_load_adjoint(model, r, C, S, hub_adj, Hbar, cbar, xbar);
    const Eigen::MatrixXd P = response::harmonic_projection(time, r.max_harmonic);
    for (int c = 0; c < nh; ++c) {
      const int f = hub[c];
      out[f] = std::move(hub_adj[c]);
      const Eigen::MatrixXd nodes_bar = Hbar[c] * P.transpose();  // m × nn
      gz.col(f).head(nx) = Eigen::Map<const Eigen::VectorXd>(nodes_bar.data(), nx);
      for (int k = 0; k < nt; ++k)
        if (const int ci = control_of(r.trim_unknowns[k]); ci >= 0) gz(nx + k, f) = cbar(ci, c);
      if (ni > 0) gz.col(f).tail(ni) = xbar.col(c);
      solved.push_back(f);
    }
  }
  if (!extra.empty()) {
    const Eigen::MatrixXd P = response::harmonic_projection(time, r.max_harmonic);
    for (int f = 0; f < nf; ++f) {
      if (extra[f].harmonics.size() == 0) continue;
      const Eigen::MatrixXd nodes_bar = extra[f].harmonics * P.transpose();
      gz.col(f).head(nx) += Eigen::Map<const Eigen::VectorXd>(nodes_bar.data(), nx);
      for (int k = 0; k < nt; ++k)
        if (const int ci = control_of(r.trim_unknowns[k]); ci >= 0) gz(nx + k, f) += extra[f].controls[ci];
      if (ni > 0 && extra[f].inflow.size() == ni) gz.col(f).tail(ni) += extra[f].inflow;
      if (std::find(solved.begin(), solved.end(), f) == solved.end()) solved.push_back(f);
    }
  }
  for (int f = 0; f < nf; ++f)
    if (functions[f].kind == FunctionKind::trim) {
      const auto it =
          std::find(r.trim_unknowns.begin(), r.trim_unknowns.end(), trim_name(functions[f].component));
      if (it == r.trim_unknowns.end()) continue;  // a trim input held fixed does not move
      gz(nx + (it - r.trim_unknowns.begin()), f) = kDegreesPerRadian;
      solved.push_back(f);
    }
  if (solved.empty()) return out;

  // Kₜᵀ λ = ∂f/∂z with the kept factorization (Eq. 8 transposed), all functions at once.
  std::sort(solved.begin(), solved.end());
  const int ns = static_cast<int>(solved.size());
  Eigen::MatrixXd rhs(nz, ns);
  for (int c = 0; c < ns; ++c) rhs.col(c) = gz.col(solved[c]);
  const Eigen::MatrixXd lambda = r.lu.transpose().solve(rhs);

  // −λᵀ ∂R/∂model: the weak form's rows at each time Gauss point (Σ w H_a r), the trim rows through
  // the hub mean loads and the flapping (as direct.cpp's right-hand side).
  const Eigen::MatrixXd trim_rows = nt > 0 ? trim_equation_rows(problem, a) : Eigen::MatrixXd::Zero(0, 8);
  const Eigen::MatrixXd tau = nt > 0 ? Eigen::MatrixXd(trim_rows.transpose() * lambda.middleRows(nx, nt))
                                     : Eigen::MatrixXd::Zero(8, ns);
  // Dynamic inflow: the multipliers of its 9 equations (the mean ν₀ row in the momentum equation's
  // place), which weigh the blade's disk loads at each point through inflow_disk_rows.
  Eigen::MatrixXd lambda_E = Eigen::MatrixXd::Zero(9, ns), disk;
  if (ni > 0) {
    lambda_E.bottomRows(ni) = lambda.bottomRows(ni);
    const auto it = std::find(r.trim_unknowns.begin(), r.trim_unknowns.end(), "inflow_ratio");
    if (it != r.trim_unknowns.end()) lambda_E.row(0) = lambda.row(nx + (it - r.trim_unknowns.begin()));
  }
  std::vector<BladeModelAdjoint> acc(ns, zero_model_adjoint(model));
  const double span = time.span(), L = model.basis.blade_length;
  const GaussRule& rule = gauss_legendre_01(time.gauss);
  Eigen::VectorXd p(m), pd(m), pdd(m);
  Eigen::MatrixXd mu(m, ns);
  for (int j = 0; j < time.elements; ++j)
    for (int g = 0; g < rule.xi.size(); ++g) {
      const double t = rule.xi[g], w = rule.weight[g] * span, psi = (j + t) * span;
      const response::LagrangeAt Sh = response::lagrange_at(time.order, t);
      p.setZero(), pd.setZero(), pdd.setZero(), mu.setZero();
      for (int k = 0; k <= time.order; ++k) {
        const int node = time.node(j, k);
        const auto X = r.nodes.col(node);
        p += Sh.H[k] * X, pd += Sh.dH[k] / span * X, pdd += Sh.ddH[k] / (span * span) * X;
        mu -= (w * Sh.H[k]) * lambda.middleRows(m * node, m);
      }
      const Eigen::MatrixXd rho =
          -(model.blades * w / (2.0 * kPi)) * response::hub_rotation(psi).transpose() * tau.topRows(6);
      const response::BladeInputs in = response::blade_inputs_at(r, model.blades, psi);
      if (ni > 0)
        disk =
            -response::inflow_disk_rows(model, r.trim.lambda, r.trim.alpha_s, w, psi).transpose() * lambda_E;
      residual_adjoint(model, p, pd, pdd, in.controls, psi, mu, rho, acc, in.inflow_1, disk);
      if (nt > 0)
        for (int c = 0; c < ns; ++c)
          acc[c].tip_w -=
              (w / (kPi * L) * (std::cos(psi) * tau(6, c) + std::sin(psi) * tau(7, c))) * p.transpose();
    }
  for (int c = 0; c < ns; ++c) accumulate(out[solved[c]], acc[c]);
  return out;
}

}  // namespace

namespace detail {

std::vector<BladeModelAdjoint> response_model_adjoints(const pipeline::Problem& problem,
                                                       const pipeline::Analysis& a,
                                                       const std::vector<std::string>& functions) {
  return response_pullback(problem, a, parse_functions(functions), {});
}

}  // namespace detail

Eigen::MatrixXd adjoint_gradient(const pipeline::Problem& problem, const pipeline::Analysis& a,
                                 const std::vector<int>& variables, const std::vector<FunctionId>& functions,
                                 std::vector<std::pair<std::string, double>>& timing_s) {
  const int nf = static_cast<int>(functions.size());
  if (!a.blade || !a.response || !a.hub)
    throw std::invalid_argument("adjoint sensitivities: the analysis has no periodic response");
  const bool need_stability = any_root(functions);
  if (need_stability && !a.stability)
    throw std::invalid_argument("adjoint sensitivities: a Floquet root is asked for, the analysis has none");
  const input::CaseInput& c = problem.input;

  // Floquet roots (Eq. 10-12): one backward sweep per root, its base-state part a right-hand side of
  // the response adjoint.
  auto t0 = Clock::now();
  std::vector<StateSeed> extra;
  std::vector<BladeModelAdjoint> stability_adj(nf);
  std::optional<stability::PerturbationModel> pm;
  if (need_stability) {
    pm.emplace(*a.blade, a.mesh, a.structure.modes, *a.response, c.analysis.stability_modes);
    // The blade frame's roots, and the multiblade stage's (with the inflow states): one sweep each.
    std::vector<FunctionId> blade_frame;
    std::vector<int> multiblade;  // indices into a.multiblade->roots
    for (const FunctionId& f : functions) {
      if (!is_root(f)) continue;
      if (!is_multiblade_root(a, f)) {
        blade_frame.push_back(f);
        continue;
      }
      const stability::MultibladeRoot* r = multiblade_root(a, f);
      if (!r)
        throw std::invalid_argument(
            fmt::format("adjoint sensitivities: unknown function '{}'", function_name(f)));
      const int k = static_cast<int>(r - a.multiblade->roots.data());
      if (std::find(multiblade.begin(), multiblade.end(), k) == multiblade.end()) multiblade.push_back(k);
    }
    const std::vector<RootAdjoint> roots =
        blade_frame.empty() ? std::vector<RootAdjoint>{}
                            : floquet_root_adjoint(*pm, *a.stability, root_labels(blade_frame));
    std::vector<MultibladeRootAdjoint> mroots;
    if (!multiblade.empty()) {
      const std::optional<stability::InflowBase> base = pipeline::inflow_base_of(a);
      mroots = multiblade_root_adjoint(*pm, *a.stability, *a.multiblade, base ? &*base : nullptr,
                                       pipeline::stability_settings(c), multiblade);
    }
    extra.resize(nf);
    for (int f = 0; f < nf; ++f) {
      if (!is_root(functions[f])) continue;
      const bool real = functions[f].kind == FunctionKind::root_damping;
      if (is_multiblade_root(a, functions[f])) {
        const int k = static_cast<int>(multiblade_root(a, functions[f]) - a.multiblade->roots.data());
        const MultibladeRootAdjoint& ra =
            mroots[std::find(multiblade.begin(), multiblade.end(), k) - multiblade.begin()];
        stability_adj[f] = real ? ra.model_real : ra.model_imag;
        extra[f].harmonics = real ? ra.harmonics_real : ra.harmonics_imag;
        extra[f].controls = real ? ra.controls_real : ra.controls_imag;
        extra[f].inflow = real ? ra.inflow_real : ra.inflow_imag;
        continue;
      }
      const std::string& label = functions[f].label;
      const RootAdjoint& ra =
          *std::find_if(roots.begin(), roots.end(), [&](const RootAdjoint& x) { return x.label == label; });
      stability_adj[f] = real ? ra.model_real : ra.model_imag;
      extra[f].harmonics = real ? ra.harmonics_real : ra.harmonics_imag;
      extra[f].controls = real ? ra.controls_real : ra.controls_imag;
    }
    timing_s.emplace_back("sensitivity.stability", seconds_since(t0));
  }

  // Periodic response, trim and hub loads (Eq. 8 transposed, Eq. 9 reversed).
  t0 = Clock::now();
  const std::vector<BladeModelAdjoint> response_adj = response_pullback(problem, a, functions, extra);
  timing_s.emplace_back("sensitivity.response", seconds_since(t0));

  // Structure: the modes' dependence through the eigenproblem's adjoint, then each variable's sections
  // (Eq. 7, 6/15, 20-21); the frequencies and the autorotation enter here.
  t0 = Clock::now();
  const response::ModalBasis& basis = a.blade->basis;
  std::vector<StructureAdjointSeed> seeds(nf);
  for (int f = 0; f < nf; ++f) {
    const FunctionId& id = functions[f];
    StructureAdjointSeed& seed = seeds[f];
    if (id.kind == FunctionKind::autorotation) {
      seed.dautorotation = 1.0;
      continue;
    }
    if (id.kind == FunctionKind::frequency) {
      const auto it = std::find(basis.labels.begin(), basis.labels.end(), id.label);
      if (it == basis.labels.end())
        throw std::invalid_argument(
            fmt::format("adjoint sensitivities: unknown function '{}'", function_name(id)));
      seed.modes = {basis.index[it - basis.labels.begin()]};
      seed.dshapes = Eigen::MatrixXd::Zero(a.mesh.free_dofs, 1);
      seed.domega = Eigen::VectorXd::Ones(1);
      continue;
    }
    seed = structure_seed(a.mesh, a.structure, *a.blade, response_adj[f]);
    if (is_root(id)) {
      // The perturbation model's own basis (response modes, then extra stability modes): its
      // modes join the seed's list (the eigenproblem adjoint is linear in each mode's weights).
      const StructureAdjointSeed sp = structure_seed(a.mesh, a.structure, pm->model(), stability_adj[f]);
      for (std::size_t e = 0; e < seed.sections.size() && e < sp.sections.size(); ++e)
        for (int i = 0; i < section::SectionProperties<double>::size; ++i)
          seed.sections[e][i] += sp.sections[e][i];
      seed.modes.insert(seed.modes.end(), sp.modes.begin(), sp.modes.end());
      Eigen::MatrixXd shapes(seed.dshapes.rows(), seed.dshapes.cols() + sp.dshapes.cols());
      shapes << seed.dshapes, sp.dshapes;
      seed.dshapes = std::move(shapes);
      Eigen::VectorXd omega(seed.domega.size() + sp.domega.size());
      omega << seed.domega, sp.domega;
      seed.domega = std::move(omega);
    }
  }
  Eigen::MatrixXd out = structure_adjoint_gradient(a.mesh, a.section_model, a.design, a.structure,
                                                   problem.baseline_autorotation_inertia, seeds, variables);
  timing_s.emplace_back("sensitivity.structure", seconds_since(t0));
  return out;
}

Eigen::MatrixXd adjoint_gradient(const pipeline::Problem& problem, const pipeline::Analysis& a,
                                 const std::vector<int>& variables, const std::vector<std::string>& functions,
                                 std::vector<std::pair<std::string, double>>& timing_s) {
  return adjoint_gradient(problem, a, variables, parse_functions(functions), timing_s);
}

}  // namespace rotoropt::sensitivity
