#pragma once
// Exact derivatives of any function templated on its scalar, by forward-mode
// automatic differentiation (fixed sizes: no heap). First derivatives: Dual, one
// pass with N directions. Second derivatives: Dual2, one pass
// giving values, the Jacobian and the Hessian of a weighted sum of outputs (what an
// SQP's Lagrangian needs).
#include <array>
#include <cmath>
#include <utility>

#include <Eigen/Core>

namespace springbok::model::ad {

/// First-order forward dual number over N inputs: Eigen's AutoDiffScalar with fixed
/// size N, without its expression templates. Every operation does AutoDiffScalar's
/// floating-point operations in its order, so its derivatives are AutoDiffScalar's bit
/// for bit (tests/model/autodiff_test.cpp); a constant carries no gradient array.
template <int N>
struct Dual {
  double v = 0.0;
  bool active = false;
  std::array<double, N> g;

  Dual() = default;
  Dual(double value) : v(value) {}  // NOLINT: implicit, as AutoDiffScalar's, for S(x) and mixed arithmetic
  static Dual variable(double x, int i) {
    Dual d(x);
    d.active = true;
    d.g.fill(0.0);
    d.g[i] = 1.0;
    return d;
  }

  friend Dual operator-(const Dual& a) { return scaled_by(a, -a.v, -1.0); }
  friend Dual operator+(const Dual& a, const Dual& b) {
    if (!a.active) return with_value(b, a.v + b.v);
    if (!b.active) return with_value(a, a.v + b.v);
    Dual c = active_with(a.v + b.v);
    for (int i = 0; i < N; ++i) c.g[i] = a.g[i] + b.g[i];
    return c;
  }
  friend Dual operator-(const Dual& a, const Dual& b) {
    if (!b.active) return with_value(a, a.v - b.v);
    if (!a.active) return scaled_by(b, a.v - b.v, -1.0);
    Dual c = active_with(a.v - b.v);
    for (int i = 0; i < N; ++i) c.g[i] = a.g[i] - b.g[i];
    return c;
  }
  friend Dual operator*(const Dual& a, const Dual& b) {
    if (!a.active) return scaled_by(b, a.v * b.v, a.v);
    if (!b.active) return scaled_by(a, a.v * b.v, b.v);
    Dual c = active_with(a.v * b.v);
    for (int i = 0; i < N; ++i) c.g[i] = a.g[i] * b.v + b.g[i] * a.v;
    return c;
  }
  friend Dual operator/(const Dual& a, const Dual& b) {
    if (!a.active && !b.active) return Dual(a.v / b.v);
    Dual c = active_with(a.v / b.v);
    const double r = 1.0 / (b.v * b.v);
    if (!b.active)
      for (int i = 0; i < N; ++i) c.g[i] = (a.g[i] * b.v) * r;
    else if (!a.active)
      for (int i = 0; i < N; ++i) c.g[i] = -(b.g[i] * a.v) * r;
    else
      for (int i = 0; i < N; ++i) c.g[i] = (a.g[i] * b.v - b.g[i] * a.v) * r;
    return c;
  }
  friend Dual operator+(const Dual& a, double b) { return with_value(a, a.v + b); }
  friend Dual operator+(double a, const Dual& b) { return with_value(b, a + b.v); }
  friend Dual operator-(const Dual& a, double b) { return with_value(a, a.v - b); }
  friend Dual operator-(double a, const Dual& b) { return scaled_by(b, a - b.v, -1.0); }
  friend Dual operator*(const Dual& a, double b) { return scaled_by(a, a.v * b, b); }
  friend Dual operator*(double a, const Dual& b) { return scaled_by(b, b.v * a, a); }
  friend Dual operator/(const Dual& a, double b) { return scaled_by(a, a.v / b, 1.0 / b); }
  friend Dual operator/(double a, const Dual& b) { return scaled_by(b, a / b.v, -a / (b.v * b.v)); }
  Dual& operator+=(const Dual& b) { return *this = *this + b; }
  Dual& operator-=(const Dual& b) { return *this = *this - b; }
  Dual& operator*=(const Dual& b) { return *this = *this * b; }
  Dual& operator/=(const Dual& b) { return *this = *this / b; }
  Dual& operator+=(double b) { return *this = *this + b; }
  Dual& operator-=(double b) { return *this = *this - b; }
  Dual& operator*=(double b) { return *this = *this * b; }
  Dual& operator/=(double b) { return *this = *this / b; }

  friend bool operator<(const Dual& a, const Dual& b) { return a.v < b.v; }
  friend bool operator>(const Dual& a, const Dual& b) { return a.v > b.v; }
  friend bool operator<=(const Dual& a, const Dual& b) { return a.v <= b.v; }
  friend bool operator>=(const Dual& a, const Dual& b) { return a.v >= b.v; }
  friend bool operator==(const Dual& a, const Dual& b) { return a.v == b.v; }
  friend bool operator!=(const Dual& a, const Dual& b) { return a.v != b.v; }

  // AutoDiffScalar's factors f'(v).
  friend Dual sqrt(const Dual& a) {
    const double s = std::sqrt(a.v);
    return scaled_by(a, s, 0.5 / s);
  }
  friend Dual sin(const Dual& a) { return scaled_by(a, std::sin(a.v), std::cos(a.v)); }
  friend Dual cos(const Dual& a) { return scaled_by(a, std::cos(a.v), -std::sin(a.v)); }
  friend Dual tanh(const Dual& a) {
    const double ch = std::cosh(a.v);
    return scaled_by(a, std::tanh(a.v), 1.0 / (ch * ch));
  }
  friend Dual exp(const Dual& a) {
    const double e = std::exp(a.v);
    return scaled_by(a, e, e);
  }
  friend Dual log(const Dual& a) { return scaled_by(a, std::log(a.v), 1.0 / a.v); }

 private:
  static Dual active_with(double value) {
    Dual c(value);
    c.active = true;
    return c;
  }
  static Dual with_value(const Dual& a, double value) {
    Dual c = a;
    c.v = value;
    return c;
  }
  static Dual scaled_by(const Dual& a, double value, double s) {
    Dual c(value);
    if (!a.active) return c;
    c.active = true;
    for (int i = 0; i < N; ++i) c.g[i] = a.g[i] * s;
    return c;
  }
};

/// Second-order forward dual number over N inputs. It is nested first-order AutoDiff
/// (AutoDiffScalar over AutoDiffScalar, what this header used before) with the
/// expression templates taken out: every operation does the nested type's
/// floating-point operations in the nested type's order, so values, Jacobians and
/// Hessians are the nested pass's bit for bit (tests/model/autodiff_test.cpp checks it
/// against the nested type). Why not a cheaper symmetric Hessian: the take-off's path
/// through both solvers turns last-bit changes of the Hessian into other iteration
/// counts and other local optima (docs/sqp.md, Evaluation), and the tables must not
/// move with a speed-up. 5-7x faster than the nested Eigen type on the take-off and
/// landing stages (no expression temporaries; docs/sqp.md, Evaluation).
///
/// Fields (the nested type's): value v with its gradient g (the inner derivatives of
/// the value), and per input j the outer derivative G[j] with its gradient H[j][.].
/// G is the Jacobian (equal to jacobian()'s bit for bit); g differs from it in the last
/// bits where a double operand was promoted to a first-order AutoDiffScalar.
/// A constant (built from a double) carries no derivative arrays (`active` false):
/// the nested type's products with its zeros add only signed zeros, so skipping them
/// changes no bit of a finite result.
template <int N>
struct Dual2 {
  double v = 0.0;
  bool active = false;
  std::array<double, N> g, G;
  std::array<double, N * N> H;  ///< H[j * N + i] = d G[j] / d x_i

  Dual2() = default;
  Dual2(double value) : v(value) {}  // NOLINT: implicit, as AutoDiffScalar's, for S(x) and mixed arithmetic
  /// Input i with value x: both gradients e_i, second derivatives zero.
  static Dual2 variable(double x, int i) {
    Dual2 d(x);
    d.active = true;
    d.g.fill(0.0);
    d.g[i] = 1.0;
    d.G = d.g;
    d.H.fill(0.0);
    return d;
  }

  friend Dual2 operator-(const Dual2& a) { return negated(a, -a.v); }
  friend Dual2 operator+(const Dual2& a, const Dual2& b) {
    if (!a.active) return with_value(b, a.v + b.v);
    if (!b.active) return with_value(a, a.v + b.v);
    Dual2 c = active_with(a.v + b.v);
    for (int i = 0; i < N; ++i) c.g[i] = a.g[i] + b.g[i], c.G[i] = a.G[i] + b.G[i];
    for (int k = 0; k < N * N; ++k) c.H[k] = a.H[k] + b.H[k];
    return c;
  }
  friend Dual2 operator-(const Dual2& a, const Dual2& b) {
    if (!b.active) return with_value(a, a.v - b.v);
    if (!a.active) return negated(b, a.v - b.v);
    Dual2 c = active_with(a.v - b.v);
    for (int i = 0; i < N; ++i) c.g[i] = a.g[i] - b.g[i], c.G[i] = a.G[i] - b.G[i];
    for (int k = 0; k < N * N; ++k) c.H[k] = a.H[k] - b.H[k];
    return c;
  }
  friend Dual2 operator*(const Dual2& a, const Dual2& b) {
    if (!a.active) return scaled(b, a.v * b.v, a.v);
    if (!b.active) return scaled(a, a.v * b.v, b.v);
    Dual2 c = active_with(a.v * b.v);
    for (int i = 0; i < N; ++i) c.g[i] = a.g[i] * b.v + b.g[i] * a.v, c.G[i] = a.G[i] * b.v + b.G[i] * a.v;
    for (int j = 0; j < N; ++j)
      for (int i = 0; i < N; ++i) {
        const int k = j * N + i;
        c.H[k] = (a.H[k] * b.v + b.g[i] * a.G[j]) + (b.H[k] * a.v + a.g[i] * b.G[j]);
      }
    return c;
  }
  friend Dual2 operator/(const Dual2& a, const Dual2& b) {
    if (!a.active && !b.active) return Dual2(a.v / b.v);
    Dual2 c = active_with(a.v / b.v);
    const double bb = b.v * b.v, r = 1.0 / bb;
    if (!b.active) {  // the nested formula with the divisor's zeros
      for (int i = 0; i < N; ++i) c.g[i] = (a.g[i] * b.v) * r, c.G[i] = (a.G[i] * b.v) * r;
      for (int k = 0; k < N * N; ++k) c.H[k] = (a.H[k] * b.v) * r;
      return c;
    }
    // ((a' b - b' a) * (1 / (b b))) with every factor a first-order dual: the inner
    // gradient of 1 / (b b) is -(bb)' / (bb)^2, (bb)' = b.g b + b.g b.
    std::array<double, N> rg;
    const double rr = 1.0 / (bb * bb);
    for (int i = 0; i < N; ++i) rg[i] = -(b.g[i] * b.v + b.g[i] * b.v) * rr;
    for (int j = 0; j < N; ++j) {
      const double d = a.active ? a.G[j] * b.v - b.G[j] * a.v : -(b.G[j] * a.v);
      c.G[j] = d * r;
      for (int i = 0; i < N; ++i) {
        const int k = j * N + i;
        const double dd = a.active ? (a.H[k] * b.v + b.g[i] * a.G[j]) - (b.H[k] * a.v + a.g[i] * b.G[j]) : -(b.H[k] * a.v);
        c.H[k] = dd * r + rg[i] * d;
      }
    }
    if (a.active)
      for (int i = 0; i < N; ++i) c.g[i] = (a.g[i] * b.v - b.g[i] * a.v) * r;
    else
      for (int i = 0; i < N; ++i) c.g[i] = -(b.g[i] * a.v) * r;
    return c;
  }
  friend Dual2 operator+(const Dual2& a, double b) { return with_value(a, a.v + b); }
  friend Dual2 operator+(double a, const Dual2& b) { return with_value(b, a + b.v); }
  friend Dual2 operator-(const Dual2& a, double b) { return with_value(a, a.v - b); }
  friend Dual2 operator-(double a, const Dual2& b) { return negated(b, a - b.v); }
  friend Dual2 operator*(const Dual2& a, double b) { return scaled(a, a.v * b, b); }
  friend Dual2 operator*(double a, const Dual2& b) { return scaled(b, b.v * a, a); }
  friend Dual2 operator/(const Dual2& a, double b) {
    // The nested type promotes b to a first-order dual: the value's gradient by the
    // quotient formula, the outer derivatives by the factor 1 / b.
    Dual2 c(a.v / b);
    if (!a.active) return c;
    c.active = true;
    const double r = 1.0 / (b * b), inv = 1.0 / b;
    for (int i = 0; i < N; ++i) c.g[i] = (a.g[i] * b) * r, c.G[i] = a.G[i] * inv;
    for (int k = 0; k < N * N; ++k) c.H[k] = a.H[k] * inv;
    return c;
  }
  friend Dual2 operator/(double a, const Dual2& b) {
    Dual2 c(a / b.v);
    if (!b.active) return c;
    c.active = true;
    // Factor q = (-a) / (b b) as a first-order dual: q' = -((bb)' (-a)) / (bb)^2.
    const double bb = b.v * b.v, q = (-a) / bb, r = 1.0 / bb, rr = 1.0 / (bb * bb);
    std::array<double, N> qg;
    for (int i = 0; i < N; ++i) {
      c.g[i] = -(b.g[i] * a) * r;
      qg[i] = -((b.g[i] * b.v + b.g[i] * b.v) * (-a)) * rr;
      c.G[i] = b.G[i] * q;
    }
    for (int j = 0; j < N; ++j)
      for (int i = 0; i < N; ++i) c.H[j * N + i] = b.H[j * N + i] * q + qg[i] * b.G[j];
    return c;
  }
  Dual2& operator+=(const Dual2& b) { return *this = *this + b; }
  Dual2& operator-=(const Dual2& b) { return *this = *this - b; }
  Dual2& operator*=(const Dual2& b) { return *this = *this * b; }
  Dual2& operator/=(const Dual2& b) { return *this = *this / b; }
  Dual2& operator+=(double b) { return *this = *this + b; }
  Dual2& operator-=(double b) { return *this = *this - b; }
  Dual2& operator*=(double b) { return *this = *this * b; }
  Dual2& operator/=(double b) { return *this = *this / b; }

  friend bool operator<(const Dual2& a, const Dual2& b) { return a.v < b.v; }
  friend bool operator>(const Dual2& a, const Dual2& b) { return a.v > b.v; }
  friend bool operator<=(const Dual2& a, const Dual2& b) { return a.v <= b.v; }
  friend bool operator>=(const Dual2& a, const Dual2& b) { return a.v >= b.v; }
  friend bool operator==(const Dual2& a, const Dual2& b) { return a.v == b.v; }
  friend bool operator!=(const Dual2& a, const Dual2& b) { return a.v != b.v; }

  // The functions the model uses, each as Eigen's AutoDiff defines it for the nested
  // type: value f(x) as a first-order dual (f(v), g f1), outer derivatives G[j] times
  // a first-order dual factor F = (F.v, F.g) (F.v = f1).
  friend Dual2 sqrt(const Dual2& a) {
    const double s = std::sqrt(a.v), f1 = 0.5 / s, ss = 1.0 / (s * s);
    return unary(a, s, f1, [&](int i) { return -((a.g[i] * f1) * 0.5) * ss; });
  }
  friend Dual2 sin(const Dual2& a) {
    const double s = std::sin(a.v), c = std::cos(a.v);
    return unary(a, s, c, [&](int i) { return a.g[i] * (-s); });
  }
  friend Dual2 cos(const Dual2& a) {
    const double s = std::sin(a.v), c = std::cos(a.v);
    return unary(a, c, -s, [&](int i) { return -(a.g[i] * c); });
  }
  friend Dual2 tanh(const Dual2& a) {
    const double ch = std::cosh(a.v), sh = std::sinh(a.v), cc = ch * ch, f1 = 1.0 / cc, r = 1.0 / (cc * cc);
    return unary(a, std::tanh(a.v), f1, [&](int i) {
      const double cg = a.g[i] * sh;
      return -(cg * ch + cg * ch) * r;
    });
  }
  friend Dual2 exp(const Dual2& a) {
    const double e = std::exp(a.v);
    return unary(a, e, e, [&](int i) { return a.g[i] * e; });
  }
  friend Dual2 log(const Dual2& a) {
    const double f1 = 1.0 / a.v, r = 1.0 / (a.v * a.v);
    return unary(a, std::log(a.v), f1, [&](int i) { return -a.g[i] * r; });
  }

 private:
  static Dual2 active_with(double value) {
    Dual2 c(value);
    c.active = true;
    return c;
  }
  static Dual2 with_value(const Dual2& a, double value) {
    Dual2 c = a;
    c.v = value;
    return c;
  }
  static Dual2 negated(const Dual2& a, double value) {
    Dual2 c(value);
    if (!a.active) return c;
    c.active = true;
    for (int i = 0; i < N; ++i) c.g[i] = -a.g[i], c.G[i] = -a.G[i];
    for (int k = 0; k < N * N; ++k) c.H[k] = -a.H[k];
    return c;
  }
  static Dual2 scaled(const Dual2& a, double value, double s) {
    Dual2 c(value);
    if (!a.active) return c;
    c.active = true;
    for (int i = 0; i < N; ++i) c.g[i] = a.g[i] * s, c.G[i] = a.G[i] * s;
    for (int k = 0; k < N * N; ++k) c.H[k] = a.H[k] * s;
    return c;
  }
  template <class FactorGradient>
  static Dual2 unary(const Dual2& a, double f0, double f1, FactorGradient&& factor_gradient) {
    Dual2 c(f0);
    if (!a.active) return c;
    c.active = true;
    std::array<double, N> fg;
    for (int i = 0; i < N; ++i) c.g[i] = a.g[i] * f1, c.G[i] = a.G[i] * f1, fg[i] = factor_gradient(i);
    for (int j = 0; j < N; ++j)
      for (int i = 0; i < N; ++i) c.H[j * N + i] = a.H[j * N + i] * f1 + fg[i] * a.G[j];
    return c;
  }
};

/// Value and Jacobian of y = f(x), f: R^N -> R^M, `f` a generic lambda
/// `(const Eigen::Matrix<S, N, 1>&) -> Eigen::Matrix<S, M, 1>`.
template <int M, int N, class F>
void jacobian(F&& f, const Eigen::Matrix<double, N, 1>& x, Eigen::Matrix<double, M, 1>& y, Eigen::Matrix<double, M, N>& J) {
  Eigen::Matrix<Dual<N>, N, 1> xd;
  for (int i = 0; i < N; ++i) xd[i] = Dual<N>::variable(x[i], i);
  const Eigen::Matrix<Dual<N>, M, 1> yd = f(xd);
  for (int r = 0; r < M; ++r) {
    y[r] = yd[r].v;
    for (int j = 0; j < N; ++j) J(r, j) = yd[r].active ? yd[r].g[j] : 0.0;
  }
}

/// One second-order pass: value y and Jacobian J of f (both equal to jacobian()'s bit
/// for bit) and the Hessian H of w . f(x) with respect to x (H(j, i) = d^2 / dx_j dx_i,
/// symmetric to rounding).
template <int M, int N, class F>
void jacobian_and_weighted_hessian(F&& f, const Eigen::Matrix<double, N, 1>& x, const Eigen::Matrix<double, M, 1>& w,
                                   Eigen::Matrix<double, M, 1>& y, Eigen::Matrix<double, M, N>& J,
                                   Eigen::Matrix<double, N, N>& H) {
  Eigen::Matrix<Dual2<N>, N, 1> xd;
  for (int i = 0; i < N; ++i) xd[i] = Dual2<N>::variable(x[i], i);
  const Eigen::Matrix<Dual2<N>, M, 1> yd = f(xd);
  H.setZero();
  for (int r = 0; r < M; ++r) {
    const Dual2<N>& o = yd[r];
    y[r] = o.v;
    if (!o.active) {
      J.row(r).setZero();
      continue;
    }
    for (int j = 0; j < N; ++j) {
      J(r, j) = o.G[j];
      for (int i = 0; i < N; ++i) H(j, i) += w[r] * o.H[j * N + i];
    }
  }
}

/// Hessian of w . f(x) with respect to x (one second-order pass).
template <int M, int N, class F>
Eigen::Matrix<double, N, N> weighted_hessian(F&& f, const Eigen::Matrix<double, N, 1>& x, const Eigen::Matrix<double, M, 1>& w) {
  Eigen::Matrix<double, M, 1> y;
  Eigen::Matrix<double, M, N> J;
  Eigen::Matrix<double, N, N> H;
  jacobian_and_weighted_hessian<M, N>(std::forward<F>(f), x, w, y, J, H);
  return H;
}

}  // namespace springbok::model::ad

namespace Eigen {
template <int N>
struct NumTraits<springbok::model::ad::Dual<N>> : NumTraits<double> {
  using Real = springbok::model::ad::Dual<N>;
  using NonInteger = Real;
  using Nested = Real;
  using Literal = double;
  enum { RequireInitialization = 1 };  // costs: double's, as AutoDiffScalar's (see Dual2's)
};
template <int N>
struct ScalarBinaryOpTraits<springbok::model::ad::Dual<N>, double> {
  using ReturnType = springbok::model::ad::Dual<N>;
};
template <int N>
struct ScalarBinaryOpTraits<double, springbok::model::ad::Dual<N>> {
  using ReturnType = springbok::model::ad::Dual<N>;
};
template <int N>
struct NumTraits<springbok::model::ad::Dual2<N>> : NumTraits<double> {
  using Real = springbok::model::ad::Dual2<N>;
  using NonInteger = Real;
  using Nested = Real;
  using Literal = double;
  // Costs stay double's, as the nested AutoDiffScalar's do: Eigen's unrolling of sums
  // and small products depends on them, and with it the order of the additions.
  enum { RequireInitialization = 1 };
};
template <int N>
struct ScalarBinaryOpTraits<springbok::model::ad::Dual2<N>, double> {
  using ReturnType = springbok::model::ad::Dual2<N>;
};
template <int N>
struct ScalarBinaryOpTraits<double, springbok::model::ad::Dual2<N>> {
  using ReturnType = springbok::model::ad::Dual2<N>;
};
}  // namespace Eigen
