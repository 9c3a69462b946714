#include "rotoropt/structure/blade_structure.hpp"

#include <cmath>
#include <numbers>

#include "rotoropt/section/distribution.hpp"

namespace rotoropt::structure {

std::array<int, kElementDofs> BladeMesh::element_total_dofs(int e) const {
  const int a = 6 * e, b = 6 * (e + 1);
  const int in = 6 * (num_elements() + 1) + 3 * e;
  return {a + kNodeV,   a + kNodeDV, b + kNodeV,   b + kNodeDV,  // v
          a + kNodeW,   a + kNodeDW, b + kNodeW,   b + kNodeDW,  // w
          a + kNodePhi, in + 0,      b + kNodePhi,               // φ
          a + kNodeU,   in + 1,      in + 2,       b + kNodeU};  // u
}

std::array<int, kElementDofs> BladeMesh::element_free_dofs(int e) const {
  auto dofs = element_total_dofs(e);
  for (int& d : dofs) d = free_index[d];
  return dofs;
}

BladeMesh make_blade_mesh(const input::CaseInput& c) {
  BladeMesh m;
  m.rotor.hub_offset = c.rotor.hub_offset;
  m.rotor.precone = c.rotor.precone_deg * std::numbers::pi / 180.0;
  m.root = c.rotor.root;
  m.flap_spring = c.rotor.flap_spring;
  m.lag_spring = c.rotor.lag_spring;
  m.lag_damper = c.rotor.lag_damper;
  const double L = 1.0 - c.rotor.hub_offset;
  const int N = c.blade.elements;
  const auto& p = c.blade.properties;
  for (int e = 0; e < N; ++e) {
    ElementGeometry g;
    const double a = c.blade.element_edges[e], b = c.blade.element_edges[e + 1];
    g.x0 = a * L;
    g.x1 = b * L;
    g.twist0 = section::value_at(p.twist_deg, p.station, a) * std::numbers::pi / 180.0;
    g.twist1 = section::value_at(p.twist_deg, p.station, b) * std::numbers::pi / 180.0;
    m.elements.push_back(g);
  }
  m.total_dofs = 6 * (N + 1) + 3 * N;
  std::vector<bool> fixed(m.total_dofs, false);
  fixed[kNodeV] = fixed[kNodeW] = fixed[kNodePhi] = fixed[kNodeU] = true;
  if (m.root == input::RootType::hingeless) fixed[kNodeDV] = fixed[kNodeDW] = true;
  m.free_index.assign(m.total_dofs, -1);
  std::vector<Motion> total_motion(m.total_dofs);
  for (int n = 0; n <= N; ++n) {
    total_motion[6 * n + kNodeV] = total_motion[6 * n + kNodeDV] = Motion::lag;
    total_motion[6 * n + kNodeW] = total_motion[6 * n + kNodeDW] = Motion::flap;
    total_motion[6 * n + kNodePhi] = Motion::torsion;
    total_motion[6 * n + kNodeU] = Motion::axial;
  }
  for (int e = 0; e < N; ++e) {
    const int in = 6 * (N + 1) + 3 * e;
    total_motion[in] = Motion::torsion;
    total_motion[in + 1] = total_motion[in + 2] = Motion::axial;
  }
  for (int d = 0; d < m.total_dofs; ++d) {
    if (fixed[d]) continue;
    m.free_index[d] = m.free_dofs++;
    m.free_motion.push_back(total_motion[d]);
  }
  return m;
}

}  // namespace rotoropt::structure
