// Structure stage: the finite-element mesh of the blade, assembly of the element matrices and the
// root boundary conditions (docs/model.md §2).
#pragma once

#include <Eigen/Core>
#include <array>
#include <vector>

#include "rotoropt/core/contract.hpp"
#include "rotoropt/input/case_input.hpp"
#include "rotoropt/section/section_properties.hpp"
#include "rotoropt/structure/beam_element.hpp"

namespace rotoropt::structure {

// Global DOF numbering: node n (0 = root) carries v, v', w, w', φ, u at 6n .. 6n+5; element e's
// interior DOFs φ_mid, u_1/3, u_2/3 follow all nodes, at 6(N+1) + 3e .. +2.
enum NodeDof { kNodeV = 0, kNodeDV = 1, kNodeW = 2, kNodeDW = 3, kNodePhi = 4, kNodeU = 5 };
enum class Motion { lag = 0, flap = 1, torsion = 2, axial = 3 };

struct BladeMesh {
  RotorGeometry rotor;
  input::RootType root = input::RootType::hingeless;
  double flap_spring = 0.0, lag_spring = 0.0, lag_damper = 0.0;
  std::vector<ElementGeometry> elements;
  int total_dofs = 0;
  std::vector<int> free_index;  // total DOF -> free DOF index, or -1 where constrained
  int free_dofs = 0;
  std::vector<Motion> free_motion;  // motion type of each free DOF

  int num_elements() const { return static_cast<int>(elements.size()); }
  // Total DOF index of each of the element's 15 local DOFs (order of shape_functions.hpp).
  std::array<int, kElementDofs> element_total_dofs(int e) const;
  // Free DOF index of each local DOF, or -1 where constrained.
  std::array<int, kElementDofs> element_free_dofs(int e) const;
  double blade_length() const { return elements.back().x1; }
};

BladeMesh make_blade_mesh(const input::CaseInput& c);

template <class T>
using MatrixX = Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic>;
template <class T>
using VectorX = Eigen::Matrix<T, Eigen::Dynamic, 1>;

template <class T>
struct StructuralMatrices {
  MatrixX<T> K, M;  // free DOFs
};

// Assemble K and M of Eq. (5) over the free DOFs, with the root springs of an articulated root.
template <class T>
StructuralMatrices<T> assemble_structure(const BladeMesh& mesh,
                                         const std::vector<section::SectionProperties<T>>& sec) {
  ROTOROPT_DEMAND_MSG(sec.size() == mesh.elements.size(), "{} sections for {} elements", sec.size(),
                      mesh.elements.size());
  const int n = mesh.free_dofs;
  StructuralMatrices<T> out;
  out.K = MatrixX<T>::Zero(n, n);
  out.M = MatrixX<T>::Zero(n, n);
  T tension(0.0);  // from the tip inward
  for (int e = mesh.num_elements() - 1; e >= 0; --e) {
    const ElementMatrices<T> em = beam_element_matrices<T>(mesh.elements[e], mesh.rotor, sec[e], tension);
    tension = tension + element_tension_increment<T>(mesh.elements[e], mesh.rotor, sec[e].mass);
    const auto dofs = mesh.element_free_dofs(e);
    for (int i = 0; i < kElementDofs; ++i) {
      if (dofs[i] < 0) continue;
      for (int j = 0; j < kElementDofs; ++j) {
        if (dofs[j] < 0) continue;
        out.K(dofs[i], dofs[j]) += em.K(i, j);
        out.M(dofs[i], dofs[j]) += em.M(i, j);
      }
    }
  }
  if (mesh.root == input::RootType::articulated) {
    out.K(mesh.free_index[kNodeDV], mesh.free_index[kNodeDV]) += mesh.lag_spring;
    out.K(mesh.free_index[kNodeDW], mesh.free_index[kNodeDW]) += mesh.flap_spring;
  }
  return out;
}

// Autorotational inertia about the shaft, ∫ m r² dx, and Eq. (6) (corrected sign, docs/model.md §2).
template <class T>
T autorotation_inertia(const BladeMesh& mesh, const std::vector<section::SectionProperties<T>>& sec) {
  ROTOROPT_DEMAND_MSG(sec.size() == mesh.elements.size(), "{} sections for {} elements", sec.size(),
                      mesh.elements.size());
  const double cb = std::cos(mesh.rotor.precone);
  T I(0.0);
  for (int e = 0; e < mesh.num_elements(); ++e) {
    const double r0 = mesh.rotor.hub_offset + mesh.elements[e].x0 * cb;
    const double r1 = mesh.rotor.hub_offset + mesh.elements[e].x1 * cb;
    I = I + sec[e].mass * ((r1 * r1 * r1 - r0 * r0 * r0) / (3.0 * cb));
  }
  return I;
}

}  // namespace rotoropt::structure
