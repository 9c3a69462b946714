// Forward-mode dual number ("Jet", after Ceres Solver): a value and N directional derivatives.
// Element routines are templates on the scalar type; instantiating them with Jet<N> gives exact
// derivatives with respect to N seeded inputs (design parameters or states).
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <ostream>

namespace rotoropt {

template <int N>
struct Jet {
  using Vec = Eigen::Matrix<double, N, 1>;
  double a = 0.0;       // value
  Vec v = Vec::Zero();  // derivatives

  Jet() = default;
  Jet(double value) : a(value) {}  // NOLINT: implicit from double, like a constant
  Jet(double value, int k) : a(value) { v[k] = 1.0; }
  Jet(double value, const Vec& d) : a(value), v(d) {}

  Jet& operator+=(const Jet& o) {
    a += o.a;
    v += o.v;
    return *this;
  }
  Jet& operator-=(const Jet& o) {
    a -= o.a;
    v -= o.v;
    return *this;
  }
  Jet& operator*=(const Jet& o) {
    *this = *this * o;
    return *this;
  }
  Jet& operator/=(const Jet& o) {
    *this = *this / o;
    return *this;
  }
  Jet operator-() const { return Jet(-a, Vec(-v)); }
  Jet operator+() const { return *this; }

  friend Jet operator+(const Jet& x, const Jet& y) { return Jet(x.a + y.a, Vec(x.v + y.v)); }
  friend Jet operator-(const Jet& x, const Jet& y) { return Jet(x.a - y.a, Vec(x.v - y.v)); }
  friend Jet operator*(const Jet& x, const Jet& y) { return Jet(x.a * y.a, Vec(x.v * y.a + y.v * x.a)); }
  friend Jet operator/(const Jet& x, const Jet& y) {
    const double inv = 1.0 / y.a;
    const double q = x.a * inv;
    return Jet(q, Vec((x.v - q * y.v) * inv));
  }
  friend Jet operator+(const Jet& x, double s) { return Jet(x.a + s, x.v); }
  friend Jet operator+(double s, const Jet& x) { return Jet(x.a + s, x.v); }
  friend Jet operator-(const Jet& x, double s) { return Jet(x.a - s, x.v); }
  friend Jet operator-(double s, const Jet& x) { return Jet(s - x.a, Vec(-x.v)); }
  friend Jet operator*(const Jet& x, double s) { return Jet(x.a * s, Vec(x.v * s)); }
  friend Jet operator*(double s, const Jet& x) { return Jet(x.a * s, Vec(x.v * s)); }
  friend Jet operator/(const Jet& x, double s) { return Jet(x.a / s, Vec(x.v / s)); }
  friend Jet operator/(double s, const Jet& x) {
    const double q = s / x.a;
    return Jet(q, Vec(x.v * (-q / x.a)));
  }

  friend bool operator<(const Jet& x, const Jet& y) { return x.a < y.a; }
  friend bool operator>(const Jet& x, const Jet& y) { return x.a > y.a; }
  friend bool operator<=(const Jet& x, const Jet& y) { return x.a <= y.a; }
  friend bool operator>=(const Jet& x, const Jet& y) { return x.a >= y.a; }
  friend bool operator==(const Jet& x, const Jet& y) { return x.a == y.a; }
  friend bool operator!=(const Jet& x, const Jet& y) { return x.a != y.a; }

  friend std::ostream& operator<<(std::ostream& os, const Jet& x) {
    return os << x.a << " [" << x.v.transpose() << "]";
  }
};

template <int N>
Jet<N> sin(const Jet<N>& x) {
  return Jet<N>(std::sin(x.a), typename Jet<N>::Vec(x.v * std::cos(x.a)));
}
template <int N>
Jet<N> cos(const Jet<N>& x) {
  return Jet<N>(std::cos(x.a), typename Jet<N>::Vec(x.v * -std::sin(x.a)));
}
template <int N>
Jet<N> tan(const Jet<N>& x) {
  const double t = std::tan(x.a);
  return Jet<N>(t, typename Jet<N>::Vec(x.v * (1.0 + t * t)));
}
template <int N>
Jet<N> exp(const Jet<N>& x) {
  const double e = std::exp(x.a);
  return Jet<N>(e, typename Jet<N>::Vec(x.v * e));
}
template <int N>
Jet<N> log(const Jet<N>& x) {
  return Jet<N>(std::log(x.a), typename Jet<N>::Vec(x.v / x.a));
}
template <int N>
Jet<N> sqrt(const Jet<N>& x) {
  const double s = std::sqrt(x.a);
  return Jet<N>(s, typename Jet<N>::Vec(x.v * (0.5 / s)));
}
template <int N>
Jet<N> abs(const Jet<N>& x) {
  return x.a < 0 ? -x : x;
}
template <int N>
Jet<N> atan2(const Jet<N>& y, const Jet<N>& x) {
  const double r2 = x.a * x.a + y.a * y.a;
  return Jet<N>(std::atan2(y.a, x.a), typename Jet<N>::Vec((y.v * x.a - x.v * y.a) / r2));
}
template <int N>
Jet<N> pow(const Jet<N>& x, double p) {
  const double f = std::pow(x.a, p);
  return Jet<N>(f, typename Jet<N>::Vec(x.v * (p * std::pow(x.a, p - 1.0))));
}

// Value of a scalar, for double or Jet (used for branching and for results).
inline double value_of(double x) {
  return x;
}
template <int N>
double value_of(const Jet<N>& x) {
  return x.a;
}

using std::abs;
using std::atan2;
using std::cos;
using std::exp;
using std::log;
using std::pow;
using std::sin;
using std::sqrt;
using std::tan;

}  // namespace rotoropt

namespace Eigen {
template <int N>
struct NumTraits<rotoropt::Jet<N>> : NumTraits<double> {
  using Real = rotoropt::Jet<N>;
  using NonInteger = rotoropt::Jet<N>;
  using Nested = rotoropt::Jet<N>;
  using Literal = double;
  enum {
    IsComplex = 0,
    IsInteger = 0,
    IsSigned = 1,
    RequireInitialization = 1,
    ReadCost = 1,
    AddCost = 3,
    MulCost = 3
  };
};
template <typename BinaryOp, int N>
struct ScalarBinaryOpTraits<rotoropt::Jet<N>, double, BinaryOp> {
  using ReturnType = rotoropt::Jet<N>;
};
template <typename BinaryOp, int N>
struct ScalarBinaryOpTraits<double, rotoropt::Jet<N>, BinaryOp> {
  using ReturnType = rotoropt::Jet<N>;
};
}  // namespace Eigen
