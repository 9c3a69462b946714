// Forward dual number over a scalar T (double or Jet<N>): a value and one directional derivative.
// Dual<Jet<N>> gives, in one pass, a Jet's local Jacobian and its derivative along a direction, the
// second derivatives the design sensitivity of the stability tangent needs (Eq. 10-12,
// floquet_sensitivity.hpp). Comparisons act on the value, as for Jet.
#pragma once

#include <array>
#include <cmath>
#include <type_traits>

#include "rotoropt/core/jet.hpp"

namespace rotoropt {

template <class T>
struct Dual {
  T a{};  // value
  T d{};  // directional derivative

  Dual() = default;
  Dual(double value) : a(value), d(0.0) {}  // NOLINT: implicit from double, like a constant
  Dual(const T& value)                      // NOLINT: implicit from T (Jet)
      requires(!std::is_same_v<T, double>)
      : a(value), d(0.0) {}
  Dual(const T& value, const T& derivative) : a(value), d(derivative) {}

  Dual& operator+=(const Dual& o) {
    a += o.a;
    d += o.d;
    return *this;
  }
  Dual& operator-=(const Dual& o) {
    a -= o.a;
    d -= o.d;
    return *this;
  }
  Dual& operator*=(const Dual& o) { return *this = *this * o; }
  Dual& operator/=(const Dual& o) { return *this = *this / o; }
  Dual operator-() const { return Dual(-a, -d); }
  Dual operator+() const { return *this; }

  friend Dual operator+(const Dual& x, const Dual& y) { return Dual(x.a + y.a, x.d + y.d); }
  friend Dual operator-(const Dual& x, const Dual& y) { return Dual(x.a - y.a, x.d - y.d); }
  friend Dual operator*(const Dual& x, const Dual& y) { return Dual(x.a * y.a, x.d * y.a + x.a * y.d); }
  friend Dual operator/(const Dual& x, const Dual& y) {
    const T q = x.a / y.a;
    return Dual(q, (x.d - q * y.d) / y.a);
  }
  friend Dual operator+(const Dual& x, double s) { return Dual(x.a + s, x.d); }
  friend Dual operator+(double s, const Dual& x) { return Dual(x.a + s, x.d); }
  friend Dual operator-(const Dual& x, double s) { return Dual(x.a - s, x.d); }
  friend Dual operator-(double s, const Dual& x) { return Dual(s - x.a, -x.d); }
  friend Dual operator*(const Dual& x, double s) { return Dual(x.a * s, x.d * s); }
  friend Dual operator*(double s, const Dual& x) { return Dual(x.a * s, x.d * s); }
  friend Dual operator/(const Dual& x, double s) { return Dual(x.a / s, x.d / s); }
  friend Dual operator/(double s, const Dual& x) {
    const T q = s / x.a;
    return Dual(q, -(q / x.a) * x.d);
  }

  friend bool operator<(const Dual& x, const Dual& y) { return value_of(x.a) < value_of(y.a); }
  friend bool operator>(const Dual& x, const Dual& y) { return value_of(x.a) > value_of(y.a); }
  friend bool operator<=(const Dual& x, const Dual& y) { return value_of(x.a) <= value_of(y.a); }
  friend bool operator>=(const Dual& x, const Dual& y) { return value_of(x.a) >= value_of(y.a); }
  friend bool operator==(const Dual& x, const Dual& y) { return value_of(x.a) == value_of(y.a); }
  friend bool operator!=(const Dual& x, const Dual& y) { return value_of(x.a) != value_of(y.a); }
};

template <class T>
double value_of(const Dual<T>& x) {
  return value_of(x.a);
}

template <class T>
Dual<T> sin(const Dual<T>& x) {
  using std::cos;
  using std::sin;
  return Dual<T>(sin(x.a), cos(x.a) * x.d);
}
template <class T>
Dual<T> cos(const Dual<T>& x) {
  using std::cos;
  using std::sin;
  return Dual<T>(cos(x.a), -(sin(x.a) * x.d));
}
template <class T>
Dual<T> tan(const Dual<T>& x) {
  using std::tan;
  const T t = tan(x.a);
  return Dual<T>(t, (1.0 + t * t) * x.d);
}
template <class T>
Dual<T> exp(const Dual<T>& x) {
  using std::exp;
  const T e = exp(x.a);
  return Dual<T>(e, e * x.d);
}
template <class T>
Dual<T> log(const Dual<T>& x) {
  using std::log;
  return Dual<T>(log(x.a), x.d / x.a);
}
template <class T>
Dual<T> sqrt(const Dual<T>& x) {
  using std::sqrt;
  const T s = sqrt(x.a);
  return Dual<T>(s, x.d * (0.5 / s));
}
template <class T>
Dual<T> abs(const Dual<T>& x) {
  return value_of(x.a) < 0.0 ? -x : x;
}
template <class T>
Dual<T> atan2(const Dual<T>& y, const Dual<T>& x) {
  using std::atan2;
  const T r2 = x.a * x.a + y.a * y.a;
  return Dual<T>(atan2(y.a, x.a), (y.d * x.a - x.d * y.a) / r2);
}
template <class T>
Dual<T> pow(const Dual<T>& x, double p) {
  using std::pow;
  return Dual<T>(pow(x.a, p), (p * pow(x.a, p - 1.0)) * x.d);
}

}  // namespace rotoropt

namespace rotoropt {

// K directional derivatives over one value: the value part (a Jet's local Jacobian, say) is computed
// once for K design directions instead of once per direction (floquet_sensitivity.cpp). Same
// arithmetic per direction as Dual<T>; comparisons act on the value.
template <class T, int K>
struct MultiDual {
  T a{};                 // value
  std::array<T, K> d{};  // directional derivatives

  MultiDual() = default;
  MultiDual(double value) : a(value) {}  // NOLINT: implicit from double, like a constant
  MultiDual(const T& value)              // NOLINT: implicit from T (Jet)
      requires(!std::is_same_v<T, double>)
      : a(value) {}

  void set_direction(int k, const T& x) { d[k] = x; }
  T direction(int k) const { return d[k]; }

  MultiDual& operator+=(const MultiDual& o) {
    a += o.a;
    for (int k = 0; k < K; ++k) d[k] += o.d[k];
    return *this;
  }
  MultiDual& operator-=(const MultiDual& o) {
    a -= o.a;
    for (int k = 0; k < K; ++k) d[k] -= o.d[k];
    return *this;
  }
  MultiDual& operator*=(const MultiDual& o) { return *this = *this * o; }
  MultiDual& operator/=(const MultiDual& o) { return *this = *this / o; }
  MultiDual operator-() const {
    MultiDual r;
    r.a = -a;
    for (int k = 0; k < K; ++k) r.d[k] = -d[k];
    return r;
  }
  MultiDual operator+() const { return *this; }

  // r = f(x) with r.d = f'(x.a) x.d.
  MultiDual scaled(const T& value, const T& slope) const {
    MultiDual r;
    r.a = value;
    for (int k = 0; k < K; ++k) r.d[k] = slope * d[k];
    return r;
  }

  friend MultiDual operator+(const MultiDual& x, const MultiDual& y) {
    MultiDual r;
    r.a = x.a + y.a;
    for (int k = 0; k < K; ++k) r.d[k] = x.d[k] + y.d[k];
    return r;
  }
  friend MultiDual operator-(const MultiDual& x, const MultiDual& y) {
    MultiDual r;
    r.a = x.a - y.a;
    for (int k = 0; k < K; ++k) r.d[k] = x.d[k] - y.d[k];
    return r;
  }
  friend MultiDual operator*(const MultiDual& x, const MultiDual& y) {
    MultiDual r;
    r.a = x.a * y.a;
    for (int k = 0; k < K; ++k) r.d[k] = x.d[k] * y.a + x.a * y.d[k];
    return r;
  }
  friend MultiDual operator/(const MultiDual& x, const MultiDual& y) {
    MultiDual r;
    r.a = x.a / y.a;
    for (int k = 0; k < K; ++k) r.d[k] = (x.d[k] - r.a * y.d[k]) / y.a;
    return r;
  }
  friend MultiDual operator+(MultiDual x, double s) {
    x.a += s;
    return x;
  }
  friend MultiDual operator+(double s, MultiDual x) {
    x.a += s;
    return x;
  }
  friend MultiDual operator-(MultiDual x, double s) {
    x.a -= s;
    return x;
  }
  friend MultiDual operator-(double s, const MultiDual& x) {
    MultiDual r = -x;
    r.a += s;
    return r;
  }
  friend MultiDual operator*(MultiDual x, double s) {
    x.a *= s;
    for (int k = 0; k < K; ++k) x.d[k] *= s;
    return x;
  }
  friend MultiDual operator*(double s, MultiDual x) { return x * s; }
  friend MultiDual operator/(MultiDual x, double s) {
    x.a /= s;
    for (int k = 0; k < K; ++k) x.d[k] /= s;
    return x;
  }
  friend MultiDual operator/(double s, const MultiDual& x) {
    const T q = s / x.a;
    return x.scaled(q, -(q / x.a));
  }

  friend bool operator<(const MultiDual& x, const MultiDual& y) { return value_of(x.a) < value_of(y.a); }
  friend bool operator>(const MultiDual& x, const MultiDual& y) { return value_of(x.a) > value_of(y.a); }
  friend bool operator<=(const MultiDual& x, const MultiDual& y) { return value_of(x.a) <= value_of(y.a); }
  friend bool operator>=(const MultiDual& x, const MultiDual& y) { return value_of(x.a) >= value_of(y.a); }
  friend bool operator==(const MultiDual& x, const MultiDual& y) { return value_of(x.a) == value_of(y.a); }
  friend bool operator!=(const MultiDual& x, const MultiDual& y) { return value_of(x.a) != value_of(y.a); }
};

// MultiDual over a Jet, laid out flat: the K directions' values (1 × K) and derivative vectors (N × K),
// so that each operation is one Eigen expression over all directions (per direction the arithmetic of
// Dual<Jet<N>>, to round-off).
template <int N, int K>
struct MultiDual<Jet<N>, K> {
  using J = Jet<N>;
  using Row = Eigen::Matrix<double, 1, K>;
  using Mat = Eigen::Matrix<double, N, K>;
  J a{};
  Row da = Row::Zero();
  Mat dv = Mat::Zero();

  struct Uninit {};
  explicit MultiDual(Uninit) : da(), dv() {}
  MultiDual() = default;
  MultiDual(double value) : a(value) {}    // NOLINT: implicit from double, like a constant
  MultiDual(const J& value) : a(value) {}  // NOLINT: implicit from Jet

  void set_direction(int k, const J& x) {
    da[k] = x.a;
    dv.col(k) = x.v;
  }
  J direction(int k) const { return J(da[k], typename J::Vec(dv.col(k))); }

  MultiDual& operator+=(const MultiDual& o) {
    a += o.a, da += o.da, dv += o.dv;
    return *this;
  }
  MultiDual& operator-=(const MultiDual& o) {
    a -= o.a, da -= o.da, dv -= o.dv;
    return *this;
  }
  MultiDual& operator*=(const MultiDual& o) { return *this = *this * o; }
  MultiDual& operator/=(const MultiDual& o) { return *this = *this / o; }
  MultiDual operator-() const {
    MultiDual r{Uninit{}};
    r.a = -a, r.da = -da, r.dv = -dv;
    return r;
  }
  MultiDual operator+() const { return *this; }

  // r = f(x) with r.d = f'(x.a) x.d (slope a Jet).
  MultiDual scaled(const J& value, const J& slope) const {
    MultiDual r{Uninit{}};
    r.a = value;
    r.da = slope.a * da;
    r.dv = slope.a * dv + slope.v.lazyProduct(da);
    return r;
  }

  friend MultiDual operator+(const MultiDual& x, const MultiDual& y) {
    MultiDual r{Uninit{}};
    r.a = x.a + y.a, r.da = x.da + y.da, r.dv = x.dv + y.dv;
    return r;
  }
  friend MultiDual operator-(const MultiDual& x, const MultiDual& y) {
    MultiDual r{Uninit{}};
    r.a = x.a - y.a, r.da = x.da - y.da, r.dv = x.dv - y.dv;
    return r;
  }
  friend MultiDual operator*(const MultiDual& x, const MultiDual& y) {
    MultiDual r{Uninit{}};
    r.a = x.a * y.a;
    r.da = x.da * y.a.a + x.a.a * y.da;
    r.dv = x.dv * y.a.a + x.a.a * y.dv + x.a.v.lazyProduct(y.da) + y.a.v.lazyProduct(x.da);
    return r;
  }
  friend MultiDual operator/(const MultiDual& x, const MultiDual& y) {
    // d = (x.d − q y.d) / y.a in Jet arithmetic, q = x.a / y.a.
    MultiDual r{Uninit{}};
    r.a = x.a / y.a;
    const double inv = 1.0 / y.a.a, q = r.a.a;
    r.da = (x.da - q * y.da) * inv;
    r.dv = (x.dv - q * y.dv - r.a.v.lazyProduct(y.da) - y.a.v.lazyProduct(r.da)) * inv;
    return r;
  }
  friend MultiDual operator+(MultiDual x, double s) {
    x.a.a += s;
    return x;
  }
  friend MultiDual operator+(double s, MultiDual x) {
    x.a.a += s;
    return x;
  }
  friend MultiDual operator-(MultiDual x, double s) {
    x.a.a -= s;
    return x;
  }
  friend MultiDual operator-(double s, const MultiDual& x) {
    MultiDual r = -x;
    r.a.a += s;
    return r;
  }
  friend MultiDual operator*(const MultiDual& x, double s) {
    MultiDual r{Uninit{}};
    r.a = x.a * s, r.da = x.da * s, r.dv = x.dv * s;
    return r;
  }
  friend MultiDual operator*(double s, const MultiDual& x) { return x * s; }
  friend MultiDual operator/(const MultiDual& x, double s) {
    MultiDual r{Uninit{}};
    r.a = x.a / s, r.da = x.da / s, r.dv = x.dv / s;
    return r;
  }
  friend MultiDual operator/(double s, const MultiDual& x) {
    const J q = s / x.a;
    return x.scaled(q, -(q / x.a));
  }

  friend bool operator<(const MultiDual& x, const MultiDual& y) { return x.a.a < y.a.a; }
  friend bool operator>(const MultiDual& x, const MultiDual& y) { return x.a.a > y.a.a; }
  friend bool operator<=(const MultiDual& x, const MultiDual& y) { return x.a.a <= y.a.a; }
  friend bool operator>=(const MultiDual& x, const MultiDual& y) { return x.a.a >= y.a.a; }
  friend bool operator==(const MultiDual& x, const MultiDual& y) { return x.a.a == y.a.a; }
  friend bool operator!=(const MultiDual& x, const MultiDual& y) { return x.a.a != y.a.a; }
};

template <int N, int K>
MultiDual<Jet<N>, K> atan2(const MultiDual<Jet<N>, K>& y, const MultiDual<Jet<N>, K>& x) {
  // d = (y.d x.a − x.d y.a) / r², r² = x.a² + y.a², in Jet arithmetic.
  using MD = MultiDual<Jet<N>, K>;
  const Jet<N> r2 = x.a * x.a + y.a * y.a;
  MD u{typename MD::Uninit{}};
  u.a = atan2(y.a, x.a);
  u.da = y.da * x.a.a - x.da * y.a.a;
  u.dv = y.dv * x.a.a + x.a.v.lazyProduct(y.da) - x.dv * y.a.a - y.a.v.lazyProduct(x.da);
  const double inv = 1.0 / r2.a;
  u.da *= inv;
  u.dv = (u.dv - r2.v.lazyProduct(u.da)) * inv;
  return u;
}

template <class T, int K>
double value_of(const MultiDual<T, K>& x) {
  return value_of(x.a);
}

template <class T, int K>
MultiDual<T, K> sin(const MultiDual<T, K>& x) {
  using std::cos;
  using std::sin;
  return x.scaled(sin(x.a), cos(x.a));
}
template <class T, int K>
MultiDual<T, K> cos(const MultiDual<T, K>& x) {
  using std::cos;
  using std::sin;
  return x.scaled(cos(x.a), -sin(x.a));
}
template <class T, int K>
MultiDual<T, K> tan(const MultiDual<T, K>& x) {
  using std::tan;
  const T t = tan(x.a);
  return x.scaled(t, 1.0 + t * t);
}
template <class T, int K>
MultiDual<T, K> exp(const MultiDual<T, K>& x) {
  using std::exp;
  const T e = exp(x.a);
  return x.scaled(e, e);
}
template <class T, int K>
MultiDual<T, K> log(const MultiDual<T, K>& x) {
  using std::log;
  return x.scaled(log(x.a), 1.0 / x.a);
}
template <class T, int K>
MultiDual<T, K> sqrt(const MultiDual<T, K>& x) {
  using std::sqrt;
  const T s = sqrt(x.a);
  return x.scaled(s, 0.5 / s);
}
template <class T, int K>
MultiDual<T, K> abs(const MultiDual<T, K>& x) {
  return value_of(x.a) < 0.0 ? -x : x;
}
template <class T, int K>
MultiDual<T, K> atan2(const MultiDual<T, K>& y, const MultiDual<T, K>& x) {
  using std::atan2;
  const T r2 = x.a * x.a + y.a * y.a;
  MultiDual<T, K> r;
  r.a = atan2(y.a, x.a);
  for (int k = 0; k < K; ++k) r.d[k] = (y.d[k] * x.a - x.d[k] * y.a) / r2;
  return r;
}
template <class T, int K>
MultiDual<T, K> pow(const MultiDual<T, K>& x, double p) {
  using std::pow;
  return x.scaled(pow(x.a, p), p * pow(x.a, p - 1.0));
}

}  // namespace rotoropt
