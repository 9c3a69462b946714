// The local inputs of one spanwise Gauss point: everything section_loads (blade_section.hpp) reads of
// the modal states, in one seed layout shared by the residual, its Jacobians and every sensitivity
// (docs/model.md §4, docs/sensitivity.md). With s = B p (modal_residual.hpp):
//   fields          s (kSlots)                         = B p
//   rates           ṡ of the slots kRateSlot (6)       = (B ṗ)[kRateSlot]
//   accelerations   s̈ of the same slots (6)           = (B p̈)[kRateSlot]
//   foreshortening  u_f = −½ pᵀGp, u̇_f = −pᵀGṗ, ü_f = −(ṗᵀGṗ + pᵀGp̈)  (G symmetric)
// and the centrifugal tension T(x) of the undeformed blade, which the loads take as its own scalar.
// Here: the layout, the base values of a point (make_point_base), the seeding of a LocalState, the
// map of state and basis directions onto the local inputs and its transpose. A new local input is
// added here (layout, base value, its rows in the maps) and in blade_section.hpp (where it acts).
#pragma once

#include <Eigen/Core>
#include <array>
#include <cmath>
#include <cstddef>
#include <type_traits>
#include <vector>

#include "rotoropt/response/blade_section.hpp"
#include "rotoropt/response/modal_residual.hpp"

namespace rotoropt::response {

// Offsets of the local inputs in every seed vector.
struct LocalInputs {
  static constexpr int kFields = 0;
  static constexpr int kRates = kFields + kSlots;
  static constexpr int kAccelerations = kRates + 6;
  static constexpr int kForeshortening = kAccelerations + 6;  // u_f, u̇_f, ü_f
  static constexpr int kUf = kForeshortening, kUfRate = kForeshortening + 1, kUfAcc = kForeshortening + 2;
  static constexpr int kCount = kForeshortening + 3;
  // The slots that carry rates and accelerations: u, v, v', w, w', φ.
  static constexpr std::array<int, 6> kRateSlot = {kSu, kSv, kSdv, kSw, kSdw, kSphi};
};
inline constexpr int kLocal = LocalInputs::kCount;
using LocalVector = Eigen::Matrix<double, kLocal, 1>;
using SlotVector = Eigen::Matrix<double, kSlots, 1>;

// The entries of a LocalState in the order of LocalInputs.
template <class T>
std::array<T*, kLocal> local_entries(LocalState<T>& st) {
  return {&st.s[0],  &st.s[1], &st.s[2],  &st.s[3],   &st.s[4], &st.s[5], &st.s[6],  &st.s[7], &st.s[8],
          &st.s[9],  &st.u_t,  &st.v_t,   &st.dv_t,   &st.w_t,  &st.dw_t, &st.phi_t, &st.u_tt, &st.v_tt,
          &st.dv_tt, &st.w_tt, &st.dw_tt, &st.phi_tt, &st.uf,   &st.uf_t, &st.uf_tt};
}

// A LocalState with entry i = input(i) (any seeding: a value, a Jet, a MultiDual over a Jet). Each entry
// is built and copied: the hot passes seed in place instead.
template <class T, class F>
LocalState<T> local_state(F&& input) {
  LocalState<T> st;
  const std::array<T*, kLocal> e = local_entries(st);
  for (int i = 0; i < kLocal; ++i) *e[i] = input(i);
  return st;
}

// The LocalState of the values x, input i seeded as direction offset + i of the Jet T (T = double:
// the values alone).
template <class T>
LocalState<T> seeded_local_state(const LocalVector& x, int offset) {
  LocalState<T> st;  // seeded in place: the Jet entries start at zero
  const std::array<T*, kLocal> e = local_entries(st);
  for (int i = 0; i < kLocal; ++i) {
    if constexpr (std::is_same_v<T, double>) {
      (void)offset;
      *e[i] = x[i];
    } else {
      e[i]->a = x[i];
      e[i]->v[offset + i] = 1.0;
    }
  }
  return st;
}

// The centrifugal tension of the undeformed blade (element-constant mass), the one formula of the
// residual and of every sensitivity: T(x) = T_outer[e] + m_e ∫_x^{x_e+1} (e + ξ cβ) cβ dξ, with
// T_outer[e] = Σ_{l>e} m_l ∫ over element l. The tension a mass per length m carries across [a, b]:
inline double carried_tension(const structure::RotorGeometry& rotor, double mass, double a, double b) {
  const double cb = std::cos(rotor.precone), e = rotor.hub_offset;
  return mass * cb * (e * (b - a) + 0.5 * cb * (b * b - a * a));
}
// ... and per unit mass, ∂T/∂m.
inline double tension_per_mass(const structure::RotorGeometry& rotor, double a, double b) {
  return carried_tension(rotor, 1.0, a, b);
}

// T_outer[e]: the tension at the outer end of each element.
inline std::vector<double> outer_tension(const BladeModel& model) {
  const int ne = static_cast<int>(model.sections.size());
  const std::vector<double>& xe = model.element_ends;
  std::vector<double> T(ne, 0.0);
  for (int k = ne - 2; k >= 0; --k)
    T[k] = T[k + 1] + carried_tension(model.rotor, model.sections[k + 1].mass, xe[k + 1], xe[k + 2]);
  return T;
}

// T(x) at a spanwise point.
inline double centrifugal_tension(const BladeModel& model, const std::vector<double>& T_outer,
                                  const SectionPoint& pt) {
  const int e = pt.element;
  return T_outer[e] + carried_tension(model.rotor, model.sections[e].mass, pt.x, model.element_ends[e + 1]);
}

// The base values of one spanwise point at (p, ṗ, p̈): the local inputs and the products they come
// from, held for the maps below (p, ṗ, p̈ by reference: they must outlive the base).
struct PointBase {
  std::size_t q = 0;
  SectionPoint pt;           // with its tension T(x)
  double own_tension = 0.0;  // ∫_x^{x_e+1} (e + ξ cβ) cβ dξ: ∂T/∂m_e
  SlotVector s, sd, sdd;     // B p, B ṗ, B p̈
  Eigen::VectorXd Gp, Gpd, Gpdd;
  LocalVector x;  // the local inputs
  const Eigen::VectorXd *p = nullptr, *pd = nullptr, *pdd = nullptr;
};

inline void make_point_base(const BladeModel& model, const std::vector<double>& T_outer, std::size_t q,
                            const Eigen::VectorXd& p, const Eigen::VectorXd& pd, const Eigen::VectorXd& pdd,
                            PointBase& b) {
  using L = LocalInputs;
  const ModalBasis& basis = model.basis;
  b.q = q;
  b.pt = basis.points[q];
  const int e = b.pt.element;
  b.own_tension = tension_per_mass(model.rotor, b.pt.x, model.element_ends[e + 1]);
  b.pt.tension = centrifugal_tension(model, T_outer, b.pt);
  const auto& B = basis.B[q];
  const auto& G = basis.G[q];
  b.s.noalias() = B * p, b.sd.noalias() = B * pd, b.sdd.noalias() = B * pdd;
  b.Gp.noalias() = G * p;
  b.Gpd.noalias() = G * pd;
  b.Gpdd.noalias() = G * pdd;
  b.x.segment<kSlots>(L::kFields) = b.s;
  for (int k = 0; k < 6; ++k)
    b.x[L::kRates + k] = b.sd[L::kRateSlot[k]], b.x[L::kAccelerations + k] = b.sdd[L::kRateSlot[k]];
  b.x[L::kUf] = -0.5 * p.dot(b.Gp);
  b.x[L::kUfRate] = -p.dot(b.Gpd);
  b.x[L::kUfAcc] = -(pd.dot(b.Gpd) + p.dot(b.Gpdd));
  b.p = &p, b.pd = &pd, b.pdd = &pdd;
}

// Jm = Jl S: a Jacobian Jl on the local inputs (rows × kLocal, further columns ignored) chained to
// (p, ṗ, p̈) through S = ∂x/∂(p, ṗ, p̈) of (B, Gp, Gṗ, Gp̈) (block-sparse; Jm: rows × 3 modes).
// Brate: work space (6 × modes), the rows of B of the rate slots.
template <class JL, class BM, class V, class JM>
void chain_to_states(const JL& Jl, const BM& B, const V& Gp, const V& Gpd, const V& Gpdd,
                     Eigen::Matrix<double, 6, Eigen::Dynamic>& Brate, JM& Jm) {
  using L = LocalInputs;
  const int n = static_cast<int>(B.cols());
  Brate.resize(6, n);
  for (int k = 0; k < 6; ++k) Brate.row(k) = B.row(L::kRateSlot[k]);
  const auto c_uf = Jl.col(L::kUf), c_uft = Jl.col(L::kUfRate), c_uftt = Jl.col(L::kUfAcc);
  Jm.leftCols(n).noalias() = Jl.middleCols(L::kFields, kSlots).lazyProduct(B);  // (dynamic blocks: the
  // baseline's summation order)
  Jm.leftCols(n).noalias() -= c_uf * Gp.transpose() + c_uft * Gpd.transpose() + c_uftt * Gpdd.transpose();
  Jm.middleCols(n, n).noalias() = Jl.middleCols(L::kRates, 6).lazyProduct(Brate);
  Jm.middleCols(n, n).noalias() -= c_uft * Gp.transpose() + 2.0 * c_uftt * Gpd.transpose();
  Jm.rightCols(n).noalias() = Jl.middleCols(L::kAccelerations, 6).lazyProduct(Brate);
  Jm.rightCols(n).noalias() -= c_uftt * Gp.transpose();
}

// S itself on n chosen stability coordinates (δp, δṗ, δp̈ of n modes): with BR = B's columns and GpR,
// GpdR, GpddR the entries of Gp, Gṗ, Gp̈ there, row i holds ∂x_i/∂(δp, δṗ, δp̈) (the Jet seeds of the
// Floquet tangents). S is linear in (BR, Gp…): with their design derivatives it gives dS.
// Row-major: the passes seed each local input from a segment of its row.
using StateMap = Eigen::Matrix<double, kLocal, Eigen::Dynamic, Eigen::RowMajor>;
template <class BR, class V>
void state_map(const BR& B, const V& GpR, const V& GpdR, const V& GpddR, StateMap& S) {
  using L = LocalInputs;
  const int n = static_cast<int>(B.cols());
  S.setZero(kLocal, 3 * n);
  S.middleRows(L::kFields, kSlots).leftCols(n) = B;
  for (int k = 0; k < 6; ++k) {
    S.row(L::kRates + k).segment(n, n) = B.row(L::kRateSlot[k]);
    S.row(L::kAccelerations + k).segment(2 * n, n) = B.row(L::kRateSlot[k]);
  }
  S.row(L::kUf).head(n) = -GpR.transpose();
  S.row(L::kUfRate).head(n) = -GpdR.transpose();
  S.row(L::kUfRate).segment(n, n) = -GpR.transpose();
  S.row(L::kUfAcc).head(n) = -GpddR.transpose();
  S.row(L::kUfAcc).segment(n, n) = -2.0 * GpdR.transpose();
  S.row(L::kUfAcc).segment(2 * n, n) = -GpR.transpose();
}

// The transpose of state_map's linear map (BR, GpR, GpdR, GpddR) → S: given S̄ (kLocal × 3n), adds
// ∂⟨S̄, S⟩ to BRb and to gp, gpd, gpdd (the bars of GpR, GpdR, GpddR).
template <class SB, class BB, class V>
void add_state_map_adjoint(const SB& Sb, BB& BRb, V& gp, V& gpd, V& gpdd) {
  using L = LocalInputs;
  const int n = static_cast<int>(BRb.cols());
  BRb += Sb.middleRows(L::kFields, kSlots).leftCols(n);
  for (int k = 0; k < 6; ++k)
    BRb.row(L::kRateSlot[k]) +=
        Sb.row(L::kRates + k).segment(n, n) + Sb.row(L::kAccelerations + k).segment(2 * n, n);
  gp -= (Sb.row(L::kUf).head(n) + Sb.row(L::kUfRate).segment(n, n) + Sb.row(L::kUfAcc).segment(2 * n, n))
            .transpose();
  gpd -= (Sb.row(L::kUfRate).head(n) + 2.0 * Sb.row(L::kUfAcc).segment(n, n)).transpose();
  gpdd -= Sb.row(L::kUfAcc).head(n).transpose();
}

// The rows of the local inputs' directions (Din: kLocal × nv, further rows untouched), the linear
// change of x (Eq. 8) along nv directions of the basis at fixed states, given as products with the base
// state dB p, dB ṗ, dB p̈ (kSlots × nv) and dG p, dG ṗ (modes × nv):
//   ds = dB p (rates, accelerations alike), du_f = −½ pᵀdG p, du̇_f = −pᵀdG ṗ, dü_f = −(ṗᵀdG ṗ + p̈ᵀdG p);
template <class M1, class M2, class M3, class M4, class M5, class DIN>
void set_basis_directions(const PointBase& b, const M1& dBp, const M2& dBpd, const M3& dBpdd, const M4& dGp,
                          const M5& dGpd, DIN& Din) {
  using L = LocalInputs;
  Din.template middleRows<kSlots>(L::kFields) = dBp;
  for (int k = 0; k < 6; ++k) {
    Din.row(L::kRates + k) = dBpd.row(L::kRateSlot[k]);
    Din.row(L::kAccelerations + k) = dBpdd.row(L::kRateSlot[k]);
  }
  Din.row(L::kUf).noalias() = -0.5 * b.p->transpose() * dGp;
  Din.row(L::kUfRate).noalias() = -b.p->transpose() * dGpd;
  Din.row(L::kUfAcc).noalias() = -(b.pd->transpose() * dGpd + b.pdd->transpose() * dGp);
}

// ... plus the change along state directions dP, dṖ, dP̈ (modes × nv) through B and G:
//   ds += B dp, du_f −= (Gp)ᵀdp, du̇_f −= (Gṗ)ᵀdp + (Gp)ᵀdṗ, dü_f −= 2(Gṗ)ᵀdṗ + (Gp̈)ᵀdp + (Gp)ᵀdp̈.
template <class BM, class M1, class M2, class M3, class DIN>
void add_state_directions(const PointBase& b, const BM& B, const M1& dP, const M2& dPd, const M3& dPdd,
                          DIN& Din) {
  using L = LocalInputs;
  Din.template middleRows<kSlots>(L::kFields).noalias() += B * dP;
  for (int k = 0; k < 6; ++k) {
    Din.row(L::kRates + k).noalias() += B.row(L::kRateSlot[k]) * dPd;
    Din.row(L::kAccelerations + k).noalias() += B.row(L::kRateSlot[k]) * dPdd;
  }
  Din.row(L::kUf).noalias() -= b.Gp.transpose() * dP;
  Din.row(L::kUfRate).noalias() -= b.Gpd.transpose() * dP + b.Gp.transpose() * dPd;
  Din.row(L::kUfAcc).noalias() -=
      2.0 * b.Gpd.transpose() * dPd + b.Gpdd.transpose() * dP + b.Gp.transpose() * dPdd;
}

// The transpose of set_basis_directions and add_state_directions for one set of input bars x̄ (kLocal): adds
// the pull-back onto the basis rows (B̄ += x̄_s pᵀ + ..., Ḡ −= ½ ū pᵀp ...) and onto the states (p̄ += Bᵀx̄_s − ū
// Gp − ..., ṗ̄, p̈̄).
template <class XB, class BB, class GB, class PB>
void add_local_input_adjoint(const PointBase& b, const Eigen::Matrix<double, kSlots, Eigen::Dynamic>& B,
                             const XB& xb, BB& Bb, GB& Gb, PB&& pb, PB&& pdb, PB&& pddb) {
  using L = LocalInputs;
  const Eigen::VectorXd &p = *b.p, &pd = *b.pd, &pdd = *b.pdd;
  const SlotVector sb = xb.template segment<kSlots>(L::kFields);
  SlotVector sdb = SlotVector::Zero(), sddb = SlotVector::Zero();
  for (int k = 0; k < 6; ++k)
    sdb[L::kRateSlot[k]] = xb[L::kRates + k], sddb[L::kRateSlot[k]] = xb[L::kAccelerations + k];
  const double u = xb[L::kUf], ut = xb[L::kUfRate], utt = xb[L::kUfAcc];
  Bb.noalias() += sb * p.transpose();
  Bb.noalias() += sdb * pd.transpose();
  Bb.noalias() += sddb * pdd.transpose();
  Gb.noalias() -= (0.5 * u) * p * p.transpose();
  Gb.noalias() -= ut * p * pd.transpose();
  Gb.noalias() -= utt * (pd * pd.transpose() + p * pdd.transpose());
  pb.noalias() += B.transpose() * sb - u * b.Gp - ut * b.Gpd - utt * b.Gpdd;  // G symmetric
  pdb.noalias() += B.transpose() * sdb - ut * b.Gp - (2.0 * utt) * b.Gpd;
  pddb.noalias() += B.transpose() * sddb - utt * b.Gp;
}

}  // namespace rotoropt::response
