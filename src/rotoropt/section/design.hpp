// Section properties and design (pipeline stage 2).
//
// The design enters the analysis through one explicit parameter vector D (docs/model.md §8): six values per
// beam element, the paper's design variables. Everything else about the section is fixed data held in
// a SectionModel built from the case. `element_sections(model, D)` maps D to the section properties of
// every element; it is a template, so D may carry derivatives (Jet) and the chain rule of Eq. (20-21)
// for the box beam comes out of the same code.
//
//   generic blade, per element:  m_ns, y_ns, y0, EIy_scale, EIz_scale, GJ_scale
//   box-beam blade, per element: m_ns, y_ns, b_s, h_s, t_b, t_h
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "rotoropt/input/case_input.hpp"
#include "rotoropt/section/boxbeam.hpp"
#include "rotoropt/section/section_properties.hpp"

namespace rotoropt::section {

inline constexpr int kDesignPerElement = input::kDesignPerElement;

// The built blade's section over the design's, of one element ([blade.property_factors], docs/model.md §8):
// mass, EIy, EIz, GJ multiply the section the design gives; b_s, h_s, t_b, t_h (box beam) multiply the
// design's box dimensions before Eq. (16-18). Constants: the design derivatives stay exact.
struct SectionFactors {
  double mass = 1.0, EIy = 1.0, EIz = 1.0, GJ = 1.0;
  double b_s = 1.0, h_s = 1.0, t_b = 1.0, t_h = 1.0;
};

// Fixed (non-design) data of the blade sections.
struct SectionModel {
  input::SectionKind kind = input::SectionKind::generic;
  int elements = 0;
  double chord = 0.055;  // c/R, to turn y_ns/c and y0/c into lengths
  // Baseline structural section of each element (generic: from [blade.properties]; box beam: the
  // properties the box does not give: km1, km2, eg, eA; its mass and stiffness come from the box).
  std::vector<SectionProperties<double>> baseline;
  BoxBeamConstants box;  // box beam only
  // Per element; empty (a model built in code, or no [blade.property_factors]): all ones.
  std::vector<SectionFactors> factors;
};

// Build the section model and the initial design vector from a case.
SectionModel make_section_model(const input::CaseInput& c);
Eigen::VectorXd initial_design(const input::CaseInput& c);
// The baseline design: the initial one without added non-structural mass (I_b of Eq. 6 refers to it).
Eigen::VectorXd baseline_design(const input::CaseInput& c);
// The same model with every factor 1: the blade as designed (I_b of Eq. 6 refers to it).
SectionModel as_designed(SectionModel model);
// Names of the design variables, e.g. "m_ns[1]" (elements counted from 1 at the root).
std::vector<std::string> design_names(const SectionModel& model);

// Section properties of element e for design D (Eq. 16-19 for the box beam).
template <class T>
SectionProperties<T> element_section(const SectionModel& model, const Eigen::Matrix<T, Eigen::Dynamic, 1>& D,
                                     int e) {
  const int k = kDesignPerElement * e;
  const T m_ns = D[k + 0];
  const T y_ns = D[k + 1] * model.chord;
  const SectionProperties<double>& b = model.baseline[e];
  const SectionFactors f =
      static_cast<std::size_t>(e) < model.factors.size() ? model.factors[e] : SectionFactors{};
  SectionProperties<T> s;
  T m_s, eg_s;
  // A factor multiplies the design variable or the section it gives: with a factor of 1 the product is
  // the value itself, bit for bit.
  if (model.kind == input::SectionKind::generic) {
    m_s = T(b.mass * f.mass);
    eg_s = T(b.eg) + D[k + 2] * model.chord;
    s.EIy = b.EIy * (D[k + 3] * f.EIy);
    s.EIz = b.EIz * (D[k + 4] * f.EIz);
    s.GJ = b.GJ * (D[k + 5] * f.GJ);
    s.EA = T(b.EA);
    s.kA = T(b.kA);
  } else {
    const BoxBeamStiffness<T> box = box_beam_stiffness(model.box, T(D[k + 2] * f.b_s), T(D[k + 3] * f.h_s),
                                                       T(D[k + 4] * f.t_b), T(D[k + 5] * f.t_h));
    m_s = box.mass * f.mass;
    eg_s = T(b.eg);
    s.EIy = box.EIy * f.EIy;
    s.EIz = box.EIz * f.EIz;
    s.GJ = box.GJ * f.GJ;
    s.EA = box.EA;
    s.kA = box.kA;
  }
  // Non-structural mass: adds to m, moves the c.g., adds m_ns y_ns² to the chordwise inertia (§8).
  s.mass = m_s + m_ns;
  s.eg = (m_s * eg_s + m_ns * y_ns) / s.mass;
  s.km1 = sqrt(m_s * (b.km1 * b.km1) / s.mass);
  s.km2 = sqrt((m_s * (b.km2 * b.km2) + m_ns * y_ns * y_ns) / s.mass);
  s.eA = T(b.eA);
  return s;
}

template <class T>
std::vector<SectionProperties<T>> element_sections(const SectionModel& model,
                                                   const Eigen::Matrix<T, Eigen::Dynamic, 1>& D) {
  std::vector<SectionProperties<T>> out;
  out.reserve(model.elements);
  for (int e = 0; e < model.elements; ++e) out.push_back(element_section<T>(model, D, e));
  return out;
}

}  // namespace rotoropt::section
