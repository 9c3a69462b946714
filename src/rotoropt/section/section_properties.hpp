// Section properties of one beam element, nondimensional (docs/model.md §1-2), templated on the scalar
// so that design derivatives flow through them (double, or Jet<N>).
#pragma once

#include <array>
#include <string_view>

namespace rotoropt::section {

template <class T>
struct SectionProperties {
  T mass;  // m / m0, structural plus non-structural
  T EIy;   // flap bending stiffness / (m0 Ω² R⁴)
  T EIz;   // lag bending stiffness
  T GJ;    // torsional stiffness
  T EA;    // axial stiffness / (m0 Ω² R²)
  T km1;   // mass radius of gyration, flapwise (thickness direction) / R
  T km2;   // mass radius of gyration, chordwise / R
  T kA;    // polar radius of gyration of the tension-carrying area / R
  T eg;    // c.g. ahead of the elastic axis / R
  T eA;    // tension axis ahead of the elastic axis / R

  static constexpr int size = 10;
  static constexpr std::array<std::string_view, size> names = {"mass", "EIy", "EIz", "GJ", "EA",
                                                               "km1",  "km2", "kA",  "eg", "eA"};
  // Uniform access by index (order of `names`), for seeding derivatives and for tests.
  T& operator[](int i) { return const_cast<T&>(static_cast<const SectionProperties&>(*this)[i]); }
  const T& operator[](int i) const {
    switch (i) {
      case 0:
        return mass;
      case 1:
        return EIy;
      case 2:
        return EIz;
      case 3:
        return GJ;
      case 4:
        return EA;
      case 5:
        return km1;
      case 6:
        return km2;
      case 7:
        return kA;
      case 8:
        return eg;
      default:
        return eA;
    }
  }

  template <class U>
  SectionProperties<U> cast() const {
    SectionProperties<U> s;
    for (int i = 0; i < size; ++i) s[i] = U((*this)[i]);
    return s;
  }
};

}  // namespace rotoropt::section
