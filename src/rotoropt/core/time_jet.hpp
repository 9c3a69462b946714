// A quantity with its first and second time derivatives (x, ẋ, ẍ), propagated exactly through
// arithmetic: used to write blade kinematics once and get velocities and accelerations from it.
#pragma once

#include <array>

#include "rotoropt/core/jet.hpp"

namespace rotoropt {

template <class T>
struct TimeJet {
  T x, d, dd;  // value, d/dt, d²/dt²
  TimeJet() : x(0.0), d(0.0), dd(0.0) {}
  TimeJet(const T& v) : x(v), d(0.0), dd(0.0) {}  // NOLINT: a constant
  TimeJet(const T& v, const T& vd, const T& vdd) : x(v), d(vd), dd(vdd) {}

  friend TimeJet operator+(const TimeJet& a, const TimeJet& b) { return {a.x + b.x, a.d + b.d, a.dd + b.dd}; }
  friend TimeJet operator-(const TimeJet& a, const TimeJet& b) { return {a.x - b.x, a.d - b.d, a.dd - b.dd}; }
  friend TimeJet operator-(const TimeJet& a) { return {-a.x, -a.d, -a.dd}; }
  friend TimeJet operator*(const TimeJet& a, const TimeJet& b) {
    return {a.x * b.x, a.d * b.x + a.x * b.d, a.dd * b.x + 2.0 * (a.d * b.d) + a.x * b.dd};
  }
  friend TimeJet operator*(const TimeJet& a, double s) { return {a.x * s, a.d * s, a.dd * s}; }
  friend TimeJet operator*(double s, const TimeJet& a) { return {a.x * s, a.d * s, a.dd * s}; }
};

template <class T>
TimeJet<T> sin(const TimeJet<T>& a) {
  using std::cos;
  using std::sin;
  const T s = sin(a.x), c = cos(a.x);
  return {s, c * a.d, c * a.dd - s * (a.d * a.d)};
}
template <class T>
TimeJet<T> cos(const TimeJet<T>& a) {
  using std::cos;
  using std::sin;
  const T s = sin(a.x), c = cos(a.x);
  return {c, -s * a.d, -s * a.dd - c * (a.d * a.d)};
}

template <class T>
using TimeVec3 = std::array<TimeJet<T>, 3>;

template <class T>
TimeVec3<T> operator+(const TimeVec3<T>& a, const TimeVec3<T>& b) {
  return {a[0] + b[0], a[1] + b[1], a[2] + b[2]};
}
template <class T>
TimeVec3<T> operator*(const TimeJet<T>& s, const TimeVec3<T>& a) {
  return {s * a[0], s * a[1], s * a[2]};
}

}  // namespace rotoropt
