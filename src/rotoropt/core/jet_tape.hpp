// Reverse mode over a Jet (reverse-over-forward): TapedJet<L> carries a Jet<L> value and records each
// operation on a JetTape, so that one backward sweep gives the gradient of a weighted sum of the Jet
// parts, Φ = Σ ⟨z̄_v, z.v⟩ + Σ z̄_a z.a, with respect to every input's value and Jet part at once.
// The adjoint pass of the Floquet tangent (docs/sensitivity.md, "Second order by reverse mode") uses it
// for ∇ₚ ⟨U, ∂out/∂δ⟩ over all 41 local inputs for the cost of a few Jet evaluations, where forward
// over forward pays 41 directions.
//
// Each node z = f(x, y) keeps f's first and second partials at the values; its Jet part is
// z.v = f_x x.v + f_y y.v, so the sweep is, for every weight set (column) w:
//   x̄_v += f_x z̄_v,  x̄_a += f_x z̄_a + f_xx ⟨x.v, z̄_v⟩ + f_xy ⟨y.v, z̄_v⟩   (and y alike).
// Comparisons act on the value, as for Jet. One tape is active per thread (JetTape::Scope).
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

#include "rotoropt/core/contract.hpp"
#include "rotoropt/core/jet.hpp"

namespace rotoropt {

template <int L>
class JetTape {
 public:
  using Vec = Eigen::Matrix<double, L, 1>;
  struct Node {
    int i = -1, j = -1;  // arguments (−1: none or a constant)
    double fx = 0.0, fy = 0.0, fxx = 0.0, fxy = 0.0, fyy = 0.0;
    bool curved = false;  // any second partial non-zero
  };

  // Makes this tape the thread's active one for the scope's lifetime.
  class Scope {
   public:
    explicit Scope(JetTape& t) : previous_(active()) { active() = &t; }
    ~Scope() { active() = previous_; }
    Scope(const Scope&) = delete;
    Scope& operator=(const Scope&) = delete;

   private:
    JetTape* previous_;
  };
  static JetTape*& active() {
    thread_local JetTape* tape = nullptr;
    return tape;
  }

  void clear() { nodes_.clear(), v_.clear(); }
  int size() const { return static_cast<int>(nodes_.size()); }
  int push(const Node& n, const Vec& v) {
    nodes_.push_back(n);
    v_.push_back(v);
    return static_cast<int>(nodes_.size()) - 1;
  }

  // The adjoints of `columns` weight sets: value parts (size × columns) and Jet parts (L × columns
  // per node); seed them (value_adjoint, jet_adjoint) after the reset, sweep, then read the inputs'.
  void reset_adjoints(int columns) {
    cols_ = columns;
    abar_.resize(std::size_t(size()) * cols_);
    vbar_.resize(std::size_t(size()) * cols_ * L);
    reached_.assign(size(), 0);
  }
  // A seed (or, after the sweep, the result) of a node; a seeded node is swept.
  double& value_adjoint(int node, int col) {
    reach(node);
    return abar_[std::size_t(node) * cols_ + col];
  }
  Eigen::Map<Vec> jet_adjoint(int node, int col) {
    reach(node);
    return Eigen::Map<Vec>(vbar_.data() + (std::size_t(node) * cols_ + col) * L);
  }

  void sweep() {
    using Cols = Eigen::Map<Eigen::Matrix<double, L, Eigen::Dynamic>>;
    using Row = Eigen::Map<Eigen::RowVectorXd>;
    Eigen::RowVectorXd dxi(cols_), dxj(cols_);
    for (int n = size() - 1; n >= 0; --n) {
      const Node& nd = nodes_[n];
      // An input, or a node no seed reaches (the root loads, say, when only g and N_x are seeded).
      if ((nd.i < 0 && nd.j < 0) || !reached_[n]) continue;
      const Cols zv(vbar_.data() + std::size_t(n) * cols_ * L, L, cols_);
      const Row za(abar_.data() + std::size_t(n) * cols_, cols_);
      const bool curved = L > 0 && nd.curved;  // L = 0: plain reverse mode, no Jet parts
      if (curved) {                            // an argument without a node (j = −1) has no second partial
        if (nd.i >= 0) dxi.noalias() = v_[nd.i].transpose() * zv;
        if (nd.j >= 0) dxj.noalias() = v_[nd.j].transpose() * zv;
      }
      if (nd.i >= 0) {
        reach(nd.i);
        Cols(vbar_.data() + std::size_t(nd.i) * cols_ * L, L, cols_) += nd.fx * zv;
        Row ia(abar_.data() + std::size_t(nd.i) * cols_, cols_);
        ia += nd.fx * za;
        if (curved) ia += nd.fxx * dxi;
        if (curved && nd.j >= 0) ia += nd.fxy * dxj;
      }
      if (nd.j >= 0) {
        reach(nd.j);
        Cols(vbar_.data() + std::size_t(nd.j) * cols_ * L, L, cols_) += nd.fy * zv;
        Row ja(abar_.data() + std::size_t(nd.j) * cols_, cols_);
        ja += nd.fy * za;
        if (curved) ja += nd.fxy * dxi + nd.fyy * dxj;  // j ≥ 0: a binary node, i ≥ 0 too
      }
    }
  }

  void reserve(int nodes) { nodes_.reserve(nodes), v_.reserve(nodes); }

 private:
  std::vector<Node> nodes_;
  std::vector<Vec, Eigen::aligned_allocator<Vec>> v_;
  int cols_ = 0;
  // A node's adjoints start at zero when a seed or the sweep first reaches it (no clearing of the
  // whole tape's adjoints per pass).
  void reach(int node) {
    if (reached_[node]) return;
    reached_[node] = 1;
    std::fill_n(abar_.begin() + std::ptrdiff_t(node) * cols_, cols_, 0.0);
    std::fill_n(vbar_.begin() + std::ptrdiff_t(node) * cols_ * L, std::ptrdiff_t(cols_) * L, 0.0);
  }

  std::vector<double> abar_, vbar_;
  std::vector<char> reached_;  // per node: some seed's adjoint flows into it
};

template <int L>
struct TapedJet {
  using J = Jet<L>;
  using Tape = JetTape<L>;
  using Node = typename Tape::Node;
  J x;          // value and Jet part
  int id = -1;  // node on the active tape, −1: a constant

  TapedJet() = default;
  TapedJet(double value) : x(value) {}  // NOLINT: implicit from double, like a constant

  // The thread's active tape: a recorded number used outside the Scope that recorded it is a bug.
  static Tape& tape() {
    Tape* t = Tape::active();
    ROTOROPT_DEMAND(t != nullptr);
    return *t;
  }
  // A new input node with this value and Jet part.
  static TapedJet input(const J& value) {
    TapedJet r;
    r.x = value;
    r.id = tape().push(Node{}, value.v);
    return r;
  }

  // z = f(a) with f' = d1, f'' = d2 at a's value; z's value and Jet part given.
  static TapedJet unary(const TapedJet& a, const J& z, double d1, double d2) {
    TapedJet r;
    r.x = z;
    if (a.id >= 0) {
      Node n;
      n.i = a.id, n.fx = d1, n.fxx = d2, n.curved = d2 != 0.0;
      r.id = tape().push(n, z.v);
    }
    return r;
  }
  // z = f(a, b) with its partials.
  static TapedJet binary(const TapedJet& a, const TapedJet& b, const J& z, double fx, double fy, double fxx,
                         double fxy, double fyy) {
    if (a.id < 0) return unary(b, z, fy, fyy);
    if (b.id < 0) return unary(a, z, fx, fxx);
    TapedJet r;
    r.x = z;
    Node n;
    n.i = a.id, n.j = b.id, n.fx = fx, n.fy = fy, n.fxx = fxx, n.fxy = fxy, n.fyy = fyy;
    n.curved = fxx != 0.0 || fxy != 0.0 || fyy != 0.0;
    r.id = tape().push(n, z.v);
    return r;
  }

  TapedJet& operator+=(const TapedJet& o) { return *this = *this + o; }
  TapedJet& operator-=(const TapedJet& o) { return *this = *this - o; }
  TapedJet& operator*=(const TapedJet& o) { return *this = *this * o; }
  TapedJet& operator/=(const TapedJet& o) { return *this = *this / o; }
  TapedJet operator-() const { return unary(*this, -x, -1.0, 0.0); }
  TapedJet operator+() const { return *this; }

  friend TapedJet operator+(const TapedJet& a, const TapedJet& b) {
    return binary(a, b, a.x + b.x, 1.0, 1.0, 0.0, 0.0, 0.0);
  }
  friend TapedJet operator-(const TapedJet& a, const TapedJet& b) {
    return binary(a, b, a.x - b.x, 1.0, -1.0, 0.0, 0.0, 0.0);
  }
  friend TapedJet operator*(const TapedJet& a, const TapedJet& b) {
    return binary(a, b, a.x * b.x, b.x.a, a.x.a, 0.0, 1.0, 0.0);
  }
  friend TapedJet operator/(const TapedJet& a, const TapedJet& b) {
    const double inv = 1.0 / b.x.a, q = a.x.a * inv;
    return binary(a, b, a.x / b.x, inv, -q * inv, 0.0, -inv * inv, 2.0 * q * inv * inv);
  }
  friend TapedJet operator+(const TapedJet& a, double s) { return unary(a, a.x + s, 1.0, 0.0); }
  friend TapedJet operator+(double s, const TapedJet& a) { return unary(a, a.x + s, 1.0, 0.0); }
  friend TapedJet operator-(const TapedJet& a, double s) { return unary(a, a.x - s, 1.0, 0.0); }
  friend TapedJet operator-(double s, const TapedJet& a) { return unary(a, s - a.x, -1.0, 0.0); }
  friend TapedJet operator*(const TapedJet& a, double s) { return unary(a, a.x * s, s, 0.0); }
  friend TapedJet operator*(double s, const TapedJet& a) { return unary(a, a.x * s, s, 0.0); }
  friend TapedJet operator/(const TapedJet& a, double s) { return unary(a, a.x / s, 1.0 / s, 0.0); }
  friend TapedJet operator/(double s, const TapedJet& a) {
    const double inv = 1.0 / a.x.a;
    return unary(a, s / a.x, -s * inv * inv, 2.0 * s * inv * inv * inv);
  }

  friend bool operator<(const TapedJet& a, const TapedJet& b) { return a.x.a < b.x.a; }
  friend bool operator>(const TapedJet& a, const TapedJet& b) { return a.x.a > b.x.a; }
  friend bool operator<=(const TapedJet& a, const TapedJet& b) { return a.x.a <= b.x.a; }
  friend bool operator>=(const TapedJet& a, const TapedJet& b) { return a.x.a >= b.x.a; }
  friend bool operator==(const TapedJet& a, const TapedJet& b) { return a.x.a == b.x.a; }
  friend bool operator!=(const TapedJet& a, const TapedJet& b) { return a.x.a != b.x.a; }
};

template <int L>
double value_of(const TapedJet<L>& a) {
  return a.x.a;
}
template <int L>
TapedJet<L> sin(const TapedJet<L>& a) {
  const double s = std::sin(a.x.a), c = std::cos(a.x.a);
  return TapedJet<L>::unary(a, Jet<L>(s, typename Jet<L>::Vec(c * a.x.v)), c, -s);
}
template <int L>
TapedJet<L> cos(const TapedJet<L>& a) {
  const double s = std::sin(a.x.a), c = std::cos(a.x.a);
  return TapedJet<L>::unary(a, Jet<L>(c, typename Jet<L>::Vec(-s * a.x.v)), -s, -c);
}
template <int L>
TapedJet<L> tan(const TapedJet<L>& a) {
  const double t = std::tan(a.x.a), d1 = 1.0 + t * t;
  return TapedJet<L>::unary(a, Jet<L>(t, typename Jet<L>::Vec(d1 * a.x.v)), d1, 2.0 * t * d1);
}
template <int L>
TapedJet<L> sqrt(const TapedJet<L>& a) {
  const double s = std::sqrt(a.x.a), d1 = 0.5 / s;
  return TapedJet<L>::unary(a, Jet<L>(s, typename Jet<L>::Vec(d1 * a.x.v)), d1, -0.5 * d1 / a.x.a);
}
template <int L>
TapedJet<L> exp(const TapedJet<L>& a) {
  const double e = std::exp(a.x.a);
  return TapedJet<L>::unary(a, Jet<L>(e, typename Jet<L>::Vec(e * a.x.v)), e, e);
}
template <int L>
TapedJet<L> log(const TapedJet<L>& a) {
  const double inv = 1.0 / a.x.a;
  return TapedJet<L>::unary(a, Jet<L>(std::log(a.x.a), typename Jet<L>::Vec(inv * a.x.v)), inv, -inv * inv);
}
template <int L>
TapedJet<L> abs(const TapedJet<L>& a) {
  return a.x.a < 0.0 ? -a : a;
}
template <int L>
TapedJet<L> pow(const TapedJet<L>& a, double p) {
  const double d1 = p * std::pow(a.x.a, p - 1.0), d2 = p * (p - 1.0) * std::pow(a.x.a, p - 2.0);
  return TapedJet<L>::unary(a, Jet<L>(std::pow(a.x.a, p), typename Jet<L>::Vec(d1 * a.x.v)), d1, d2);
}
template <int L>
TapedJet<L> atan2(const TapedJet<L>& y, const TapedJet<L>& x) {
  const double r2 = x.x.a * x.x.a + y.x.a * y.x.a, fy = x.x.a / r2, fx = -y.x.a / r2;  // ∂/∂y, ∂/∂x
  const double r4 = r2 * r2;
  const double fyy = -2.0 * x.x.a * y.x.a / r4, fxx = -fyy, fxy = (y.x.a * y.x.a - x.x.a * x.x.a) / r4;
  const Jet<L> z(std::atan2(y.x.a, x.x.a), typename Jet<L>::Vec(fy * y.x.v + fx * x.x.v));
  return TapedJet<L>::binary(y, x, z, fy, fx, fyy, fxy, fxx);
}

}  // namespace rotoropt
