// The tangent passes of floquet_core.hpp, included by the translation units that instantiate them
// (floquet_pass_<L>.cpp, one per Jet size: section_loads over a MultiDual<Jet<L>, K> is heavy to compile).
#pragma once

#include "rotoropt/core/dual.hpp"
#include "rotoropt/core/jet.hpp"
#include "rotoropt/core/jet_tape.hpp"
#include "rotoropt/response/blade_section.hpp"
#include "rotoropt/sensitivity/floquet_core.hpp"

namespace rotoropt::sensitivity::floquet {

// The value and the Jet part (the chunk's entries of the map S) of every local input, written into
// LocalState entries that start at zero.
template <class MD>
void seed_chunk(const StabilityPoint& sp, Chunk ch, const std::array<MD*, kLocal>& e) {
  for (int i = 0; i < kLocal; ++i) {
    MD& x = *e[i];
    x.a.a = sp.base.x[i];
    x.a.v.head(ch.len) = sp.S.row(i).segment(ch.c0, ch.len).transpose();
  }
}

// With inflow, the unit Jet seeds of (λ, λₛ, λ_c) on the coordinates 3n … 3n + 2 within the chunk.
template <class J>
void seed_inflow(int n3, Chunk ch, int k, J& x) {
  const int col = n3 + k - ch.c0;
  if (col >= 0 && col < ch.len) x.v[col] = 1.0;
}

// The Jet parts are ∂(g, N_x)/∂(δp, δṗ, δp̈) of the chunk (s = B(p + δp), u_f = −½ (p + δp)ᵀG(p + δp),
// ...), the dual parts their design derivatives along the directions [v0, v0 + count).
template <int L, int K>
void tangent_pass(const PassInput& in, Chunk ch, int v0, int count, TangentJacobian& out) {
  using MD = MultiDual<Jet<L>, K>;
  const StabilityPoint& sp = *in.point;
  const response::PointBase& pb = sp.base;
  const response::BladeModel& model = *in.model;
  const std::vector<PointDirection>& dirs = *in.directions;
  const int pe = pb.pt.element;
  // Seeded in place (the entries start at zero): the chunk's entries of S and dS, no temporaries.
  response::LocalState<MD> st;
  const std::array<MD*, kLocal> e = response::local_entries(st);
  seed_chunk(sp, ch, e);
  for (int j = 0; j < count; ++j) {
    const PointDirection& d = dirs[v0 + j];
    for (int i = 0; i < kLocal; ++i) {
      MD& x = *e[i];
      x.da[j] = d.dx[i];
      x.dv.col(j).head(ch.len) = d.dS.row(i).segment(ch.c0, ch.len).transpose();
    }
  }
  section::SectionProperties<MD> sec;
  for (int i = 0; i < kSec; ++i) sec[i] = MD(Jet<L>(model.sections[pe][i]));
  const auto& ctl = *in.controls;
  response::Controls<MD> cd{MD(Jet<L>(ctl[0])), MD(Jet<L>(ctl[1])), MD(Jet<L>(ctl[2])), MD(Jet<L>(ctl[3])),
                            MD(Jet<L>(ctl[4]))};
  MD* cds[kControls] = {&cd.theta0, &cd.theta1c, &cd.theta1s, &cd.lambda, &cd.alpha_s};
  MD tension{Jet<L>(pb.pt.tension)};
  const int n3 = 3 * static_cast<int>(sp.BR.cols());
  if (in.inflow) {
    cd.lambda_1s = MD(Jet<L>(in.inflow_1[0]));
    cd.lambda_1c = MD(Jet<L>(in.inflow_1[1]));
    seed_inflow(n3, ch, 0, cd.lambda.a);
    seed_inflow(n3, ch, 1, cd.lambda_1s.a);
    seed_inflow(n3, ch, 2, cd.lambda_1c.a);
  }
  for (int j = 0; j < count; ++j) {
    const PointDirection& d = dirs[v0 + j];
    if (d.own)
      for (int i = 0; i < kSec; ++i) sec[i].set_direction(j, Jet<L>(d.dsection[i]));
    for (int k = 0; k < kControls; ++k) cds[k]->set_direction(j, Jet<L>(d.dcontrols[k]));
    if (in.inflow) {
      cd.lambda_1s.set_direction(j, Jet<L>(d.dinflow_1[0]));
      cd.lambda_1c.set_direction(j, Jet<L>(d.dinflow_1[1]));
    }
    tension.set_direction(j, Jet<L>(d.dtension));
  }
  const response::LocalOutput<MD> o = response::section_loads_at_tension<MD, MD>(
      pb.pt, sec, model.rotor, model.aero, st, cd, in.psi, tension);
  for (int k = 0; k < kSlots; ++k) out.Jg.row(k).segment(ch.c0, ch.len) = o.g[k].a.v.head(ch.len).transpose();
  out.JN.segment(ch.c0, ch.len) = o.axial_load.a.v.head(ch.len).transpose();
  out.N = o.axial_load.a.a;
  const int coords = static_cast<int>(out.JN.size());
  for (int j = 0; j < count; ++j) {
    const int c = v0 + j, at = coords * c + ch.c0;
    for (int k = 0; k < kSlots; ++k)
      out.dJg.row(k).segment(at, ch.len) = o.g[k].dv.col(j).head(ch.len).transpose();
    out.dJN.segment(at, ch.len) = o.axial_load.dv.col(j).head(ch.len).transpose();
    out.dN[c] = o.axial_load.da[j];
  }
  if (in.inflow) {
    const MD moment = o.disk_arm * o.disk_load;
    out.Jd.row(0).segment(ch.c0, ch.len) = o.disk_load.a.v.head(ch.len).transpose();
    out.Jd.row(1).segment(ch.c0, ch.len) = moment.a.v.head(ch.len).transpose();
    for (int j = 0; j < count; ++j) {
      const int at = coords * (v0 + j) + ch.c0;
      out.dJd.row(0).segment(at, ch.len) = o.disk_load.dv.col(j).head(ch.len).transpose();
      out.dJd.row(1).segment(at, ch.len) = moment.dv.col(j).head(ch.len).transpose();
    }
  }
}

// The forward-over-forward pass of the adjoint: the Jet parts as tangent_pass's, the outer
// directions unit changes of the inputs.
template <int L>
void second_order_pass(const PassInput& in, Chunk ch, TangentSecondOrder& out) {
  using MD = MultiDual<Jet<L>, kIn>;
  const StabilityPoint& sp = *in.point;
  const response::PointBase& pb = sp.base;
  const response::BladeModel& model = *in.model;
  const int pe = pb.pt.element;
  // Seeded in place (the entries start at zero): the chunk's entries of S, a unit outer direction each.
  response::LocalState<MD> st;
  const std::array<MD*, kLocal> e = response::local_entries(st);
  seed_chunk(sp, ch, e);
  for (int i = 0; i < kLocal; ++i) e[i]->da[i] = 1.0;
  section::SectionProperties<MD> sec;
  for (int i = 0; i < kSec; ++i) {
    sec[i] = MD(Jet<L>(model.sections[pe][i]));
    sec[i].da[kSecAt + i] = 1.0;
  }
  const auto& ctl = *in.controls;
  response::Controls<MD> cd{MD(Jet<L>(ctl[0])), MD(Jet<L>(ctl[1])), MD(Jet<L>(ctl[2])), MD(Jet<L>(ctl[3])),
                            MD(Jet<L>(ctl[4]))};
  MD* cds[kControls] = {&cd.theta0, &cd.theta1c, &cd.theta1s, &cd.lambda, &cd.alpha_s};
  for (int k = 0; k < kControls; ++k) cds[k]->da[kCtlAt + k] = 1.0;
  MD T{Jet<L>(pb.pt.tension)};
  T.da[kTenAt] = 1.0;
  const response::LocalOutput<MD> o =
      response::section_loads_at_tension<MD, MD>(pb.pt, sec, model.rotor, model.aero, st, cd, in.psi, T);
  for (int k = 0; k < kSlots; ++k) {
    out.Jg.row(k).segment(ch.c0, ch.len) = o.g[k].a.v.head(ch.len).transpose();
    out.Jx.row(k) = o.g[k].da.template leftCols<kLocal>();
    out.H[k].middleRows(ch.c0, ch.len) = o.g[k].dv.topRows(ch.len);
  }
  out.JN.segment(ch.c0, ch.len) = o.axial_load.a.v.head(ch.len).transpose();
  out.Jx.row(kSlots) = o.axial_load.da.template leftCols<kLocal>();
  out.H[kSlots].middleRows(ch.c0, ch.len) = o.axial_load.dv.topRows(ch.len);
  out.dN = o.axial_load.da;
  out.N = o.axial_load.a.a;
}

// The reverse pass: the inputs as tape nodes 0 … kIn − 1 in the order of the layout (local inputs,
// sections, tension, controls), the Jet parts the chunk's entries of S; one sweep for all weight sets.
template <int L>
void reverse_pass(const PassInput& in, Chunk ch, bool first, const std::vector<Eigen::MatrixXd>& U,
                  const std::vector<double>& c, TangentReverse& out) {
  using TJ = TapedJet<L>;
  thread_local JetTape<L> tape;
  tape.clear();
  const typename JetTape<L>::Scope scope(tape);
  const StabilityPoint& sp = *in.point;
  const response::PointBase& pb = sp.base;
  const response::BladeModel& model = *in.model;
  const int pe = pb.pt.element;
  response::LocalState<TJ> st;
  const std::array<TJ*, kLocal> e = response::local_entries(st);
  for (int i = 0; i < kLocal; ++i) {
    Jet<L> x(sp.base.x[i]);
    x.v.head(ch.len) = sp.S.row(i).segment(ch.c0, ch.len).transpose();
    *e[i] = TJ::input(x);
  }
  section::SectionProperties<TJ> sec;
  for (int i = 0; i < kSec; ++i) sec[i] = TJ::input(Jet<L>(model.sections[pe][i]));
  const TJ T = TJ::input(Jet<L>(pb.pt.tension));
  const auto& ctl = *in.controls;
  const int n3 = 3 * static_cast<int>(sp.BR.cols());
  Jet<L> lam(ctl[3]);
  if (in.inflow) seed_inflow(n3, ch, 0, lam);
  const TJ c0 = TJ::input(Jet<L>(ctl[0])), c1 = TJ::input(Jet<L>(ctl[1])), c2 = TJ::input(Jet<L>(ctl[2])),
           c3 = TJ::input(lam), c4 = TJ::input(Jet<L>(ctl[4]));
  response::Controls<TJ> cd{c0, c1, c2, c3, c4};
  if (in.inflow) {  // tape nodes kIn, kIn + 1
    Jet<L> ls(in.inflow_1[0]), lc(in.inflow_1[1]);
    seed_inflow(n3, ch, 1, ls);
    seed_inflow(n3, ch, 2, lc);
    cd.lambda_1s = TJ::input(ls);
    cd.lambda_1c = TJ::input(lc);
  }
  const response::LocalOutput<TJ> o =
      response::section_loads_at_tension<TJ, TJ>(pb.pt, sec, model.rotor, model.aero, st, cd, in.psi, T);
  for (int k = 0; k < kSlots; ++k) out.Jg.row(k).segment(ch.c0, ch.len) = o.g[k].x.v.head(ch.len).transpose();
  out.JN.segment(ch.c0, ch.len) = o.axial_load.x.v.head(ch.len).transpose();
  out.N = o.axial_load.x.a;
  TJ moment;
  if (in.inflow) {
    moment = o.disk_arm * o.disk_load;
    out.Jd.row(0).segment(ch.c0, ch.len) = o.disk_load.x.v.head(ch.len).transpose();
    out.Jd.row(1).segment(ch.c0, ch.len) = moment.x.v.head(ch.len).transpose();
  }
  const int nf = static_cast<int>(U.size());
  tape.reset_adjoints(nf);
  for (int f = 0; f < nf; ++f) {
    for (int k = 0; k < kSlots; ++k)
      if (o.g[k].id >= 0) tape.jet_adjoint(o.g[k].id, f).head(ch.len) += U[f].row(k).segment(ch.c0, ch.len);
    if (o.axial_load.id >= 0) {
      tape.jet_adjoint(o.axial_load.id, f).head(ch.len) += U[f].row(kSlots).segment(ch.c0, ch.len);
      if (first) tape.value_adjoint(o.axial_load.id, f) += c[f];
    }
    if (in.inflow) {
      if (o.disk_load.id >= 0)
        tape.jet_adjoint(o.disk_load.id, f).head(ch.len) += U[f].row(kOut).segment(ch.c0, ch.len);
      if (moment.id >= 0)
        tape.jet_adjoint(moment.id, f).head(ch.len) += U[f].row(kOut + 1).segment(ch.c0, ch.len);
    }
  }
  tape.sweep();
  for (int f = 0; f < nf; ++f) {
    if (in.inflow)
      for (int i = 0; i < 2; ++i) out.xb_inflow[f][i] += tape.value_adjoint(kIn + i, f);
    for (int i = 0; i < kIn; ++i) out.xb[f][i] += tape.value_adjoint(i, f);
    for (int i = 0; i < kLocal; ++i)
      out.Sb[f].row(i).segment(ch.c0, ch.len) = tape.jet_adjoint(i, f).head(ch.len).transpose();
  }
}

}  // namespace rotoropt::sensitivity::floquet

// The explicit instantiations of one Jet size (the batch sizes of tangent_jacobian).
#define ROTOROPT_FLOQUET_PASSES(L)                                                                  \
  namespace rotoropt::sensitivity::floquet {                                                        \
  template void tangent_pass<L, 4>(const PassInput&, Chunk, int, int, TangentJacobian&);            \
  template void tangent_pass<L, 8>(const PassInput&, Chunk, int, int, TangentJacobian&);            \
  template void tangent_pass<L, 16>(const PassInput&, Chunk, int, int, TangentJacobian&);           \
  template void tangent_pass<L, 30>(const PassInput&, Chunk, int, int, TangentJacobian&);           \
  template void second_order_pass<L>(const PassInput&, Chunk, TangentSecondOrder&);                 \
  template void reverse_pass<L>(const PassInput&, Chunk, bool, const std::vector<Eigen::MatrixXd>&, \
                                const std::vector<double>&, TangentReverse&);                       \
  }
