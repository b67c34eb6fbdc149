#include "springbok/problem_suite/problem_suite.hpp"

#include <cmath>
#include <Eigen/LU>
#include <numbers>

#include "springbok/model/autodiff.hpp"

namespace springbok::solver::suite {

namespace ad = springbok::model::ad;
using std::numbers::pi;

namespace {

constexpr double inf = kInfinity;

template <class T> T sq(const T& a) { return a * a; }

// A small dense NLP whose derivatives come from forward-mode AD of P's templates.
template <class P> class AdNlp final : public Nlp {
 public:
  static constexpr int N = P::N, M = P::M;
  using VecN = Eigen::Matrix<double, N, 1>;
  std::string name() const override { return P::name; }
  int num_variables() const override { return N; }
  int num_constraints() const override { return M; }
  void bounds(Vec x_lo, Vec x_hi, Vec g_lo, Vec g_hi) const override {
    x_lo.setConstant(-inf);
    x_hi.setConstant(inf);
    P::bounds(x_lo, x_hi, g_lo, g_hi);
  }
  void initial_point(Vec x) const override { P::start(x); }
  void jacobian_structure(std::vector<int>& rows, std::vector<int>& cols) const override {
    rows.clear();
    cols.clear();
    for (int j = 0; j < N; ++j)
      for (int i = 0; i < M; ++i) rows.push_back(i), cols.push_back(j);
  }
  void hessian_structure(std::vector<int>& rows, std::vector<int>& cols) const override {
    rows.clear();
    cols.clear();
    for (int j = 0; j < N; ++j)
      for (int i = j; i < N; ++i) rows.push_back(i), cols.push_back(j);
  }
  bool objective(ConstVec x, double& f) override {
    f = P::f(VecN(x));
    return true;
  }
  bool gradient(ConstVec x, Vec grad) override {
    Eigen::Matrix<double, 1, 1> y;
    Eigen::Matrix<double, 1, N> J;
    ad::jacobian<1, N>([](const auto& v) { return Eigen::Matrix<typename std::decay_t<decltype(v)>::Scalar, 1, 1>(P::f(v)); },
                       VecN(x), y, J);
    grad = J.transpose();
    return true;
  }
  bool constraints(ConstVec x, Vec g) override {
    g = P::c(VecN(x));
    return true;
  }
  bool jacobian(ConstVec x, Vec values) override {
    Eigen::Matrix<double, M, 1> y;
    Eigen::Matrix<double, M, N> J;
    ad::jacobian<M, N>([](const auto& v) { return P::c(v); }, VecN(x), y, J);
    values = J.reshaped();
    return true;
  }
  bool hessian(ConstVec x, double objective_factor, ConstVec lambda, Vec values) override {
    Eigen::Matrix<double, M + 1, 1> w;
    w << objective_factor, lambda;
    const Eigen::Matrix<double, N, N> H = ad::weighted_hessian<M + 1, N>(
        [](const auto& v) {
          using S = typename std::decay_t<decltype(v)>::Scalar;
          Eigen::Matrix<S, M + 1, 1> out;
          out << P::f(v), P::c(v);
          return out;
        },
        VecN(x), w);
    int e = 0;
    for (int j = 0; j < N; ++j)
      for (int i = j; i < N; ++i) values[e++] = H(i, j);
    return true;
  }
};

template <int N_, int M_> struct Dims {
  static constexpr int N = N_, M = M_;
  template <class S> using V = Eigen::Matrix<S, N_, 1>;
  template <class S> using C = Eigen::Matrix<S, M_, 1>;
};

// ---- Hock-Schittkowski problems (numbering and data of the 1981 collection) ----
struct Hs6 : Dims<2, 1> {
  static constexpr const char* name = "HS6";
  static void start(Vec x) { x << -1.2, 1.0; }
  static void bounds(Vec, Vec, Vec gl, Vec gu) { gl << 0; gu << 0; }
  template <class V> static typename V::Scalar f(const V& x) { return sq(1 - x[0]); }
  template <class V> static auto c(const V& x) { return C<typename V::Scalar>(10 * (x[1] - sq(x[0]))); }
};
struct Hs7 : Dims<2, 1> {
  static constexpr const char* name = "HS7";
  static void start(Vec x) { x << 2, 2; }
  static void bounds(Vec, Vec, Vec gl, Vec gu) { gl << 0; gu << 0; }
  template <class V> static typename V::Scalar f(const V& x) { return log(1 + sq(x[0])) - x[1]; }
  template <class V> static auto c(const V& x) { return C<typename V::Scalar>(sq(1 + sq(x[0])) + sq(x[1]) - 4); }
};
struct Hs9 : Dims<2, 1> {
  static constexpr const char* name = "HS9";
  static void start(Vec x) { x << 0, 0; }
  static void bounds(Vec, Vec, Vec gl, Vec gu) { gl << 0; gu << 0; }
  template <class V> static typename V::Scalar f(const V& x) { return sin(pi * x[0] / 12) * cos(pi * x[1] / 16); }
  template <class V> static auto c(const V& x) { return C<typename V::Scalar>(4 * x[0] - 3 * x[1]); }
};
struct Hs10 : Dims<2, 1> {
  static constexpr const char* name = "HS10";
  static void start(Vec x) { x << -10, 10; }
  static void bounds(Vec, Vec, Vec gl, Vec gu) { gl << 0; gu << inf; }
  template <class V> static typename V::Scalar f(const V& x) { return x[0] - x[1]; }
  template <class V> static auto c(const V& x) { return C<typename V::Scalar>(-3 * sq(x[0]) + 2 * x[0] * x[1] - sq(x[1]) + 1); }
};
struct Hs11 : Dims<2, 1> {
  static constexpr const char* name = "HS11";
  static void start(Vec x) { x << 4.9, 0.1; }
  static void bounds(Vec, Vec, Vec gl, Vec gu) { gl << 0; gu << inf; }
  template <class V> static typename V::Scalar f(const V& x) { return sq(x[0] - 5) + sq(x[1]) - 25; }
  template <class V> static auto c(const V& x) { return C<typename V::Scalar>(-sq(x[0]) + x[1]); }
};
struct Hs12 : Dims<2, 1> {
  static constexpr const char* name = "HS12";
  static void start(Vec x) { x << 0, 0; }
  static void bounds(Vec, Vec, Vec gl, Vec gu) { gl << 0; gu << inf; }
  template <class V> static typename V::Scalar f(const V& x) { return 0.5 * sq(x[0]) + sq(x[1]) - x[0] * x[1] - 7 * x[0] - 7 * x[1]; }
  template <class V> static auto c(const V& x) { return C<typename V::Scalar>(25 - 4 * sq(x[0]) - sq(x[1])); }
};
struct Hs14 : Dims<2, 2> {
  static constexpr const char* name = "HS14";
  static void start(Vec x) { x << 2, 2; }
  static void bounds(Vec, Vec, Vec gl, Vec gu) { gl << 0, 0; gu << 0, inf; }
  template <class V> static typename V::Scalar f(const V& x) { return sq(x[0] - 2) + sq(x[1] - 1); }
  template <class V> static auto c(const V& x) {
    C<typename V::Scalar> r;
    r << x[0] - 2 * x[1] + 1, -sq(x[0]) / 4 - sq(x[1]) + 1;
    return r;
  }
};
struct Hs21 : Dims<2, 1> {
  static constexpr const char* name = "HS21";
  static void start(Vec x) { x << -1, -1; }
  static void bounds(Vec xl, Vec xu, Vec gl, Vec gu) { xl << 2, -50; xu << 50, 50; gl << 0; gu << inf; }
  template <class V> static typename V::Scalar f(const V& x) { return 0.01 * sq(x[0]) + sq(x[1]) - 100; }
  template <class V> static auto c(const V& x) { return C<typename V::Scalar>(10 * x[0] - x[1] - 10); }
};
struct Hs27 : Dims<3, 1> {
  static constexpr const char* name = "HS27";
  static void start(Vec x) { x << 2, 2, 2; }
  static void bounds(Vec, Vec, Vec gl, Vec gu) { gl << 0; gu << 0; }
  template <class V> static typename V::Scalar f(const V& x) { return 0.01 * sq(x[0] - 1) + sq(x[1] - sq(x[0])); }
  template <class V> static auto c(const V& x) { return C<typename V::Scalar>(x[0] + sq(x[2]) + 1); }
};
struct Hs28 : Dims<3, 1> {
  static constexpr const char* name = "HS28";
  static void start(Vec x) { x << -4, 1, 1; }
  static void bounds(Vec, Vec, Vec gl, Vec gu) { gl << 0; gu << 0; }
  template <class V> static typename V::Scalar f(const V& x) { return sq(x[0] + x[1]) + sq(x[1] + x[2]); }
  template <class V> static auto c(const V& x) { return C<typename V::Scalar>(x[0] + 2 * x[1] + 3 * x[2] - 1); }
};
struct Hs35 : Dims<3, 1> {
  static constexpr const char* name = "HS35";
  static void start(Vec x) { x << 0.5, 0.5, 0.5; }
  static void bounds(Vec xl, Vec, Vec gl, Vec gu) { xl.setZero(); gl << 0; gu << inf; }
  template <class V> static typename V::Scalar f(const V& x) {
    return 9 - 8 * x[0] - 6 * x[1] - 4 * x[2] + 2 * sq(x[0]) + 2 * sq(x[1]) + sq(x[2]) + 2 * x[0] * x[1] + 2 * x[0] * x[2];
  }
  template <class V> static auto c(const V& x) { return C<typename V::Scalar>(3 - x[0] - x[1] - 2 * x[2]); }
};
struct Hs39 : Dims<4, 2> {
  static constexpr const char* name = "HS39";
  static void start(Vec x) { x.setConstant(2); }
  static void bounds(Vec, Vec, Vec gl, Vec gu) { gl.setZero(); gu.setZero(); }
  template <class V> static typename V::Scalar f(const V& x) { return -x[0]; }
  template <class V> static auto c(const V& x) {
    C<typename V::Scalar> r;
    r << x[1] - x[0] * x[0] * x[0] - sq(x[2]), sq(x[0]) - x[1] - sq(x[3]);
    return r;
  }
};
struct Hs40 : Dims<4, 3> {
  static constexpr const char* name = "HS40";
  static void start(Vec x) { x.setConstant(0.8); }
  static void bounds(Vec, Vec, Vec gl, Vec gu) { gl.setZero(); gu.setZero(); }
  template <class V> static typename V::Scalar f(const V& x) { return -x[0] * x[1] * x[2] * x[3]; }
  template <class V> static auto c(const V& x) {
    C<typename V::Scalar> r;
    r << x[0] * x[0] * x[0] + sq(x[1]) - 1, sq(x[0]) * x[3] - x[2], sq(x[3]) - x[1];
    return r;
  }
};
struct Hs42 : Dims<4, 2> {
  static constexpr const char* name = "HS42";
  static void start(Vec x) { x.setConstant(1); }
  static void bounds(Vec, Vec, Vec gl, Vec gu) { gl.setZero(); gu.setZero(); }
  template <class V> static typename V::Scalar f(const V& x) { return sq(x[0] - 1) + sq(x[1] - 2) + sq(x[2] - 3) + sq(x[3] - 4); }
  template <class V> static auto c(const V& x) {
    C<typename V::Scalar> r;
    r << x[0] - 2, sq(x[2]) + sq(x[3]) - 2;
    return r;
  }
};
struct Hs43 : Dims<4, 3> {
  static constexpr const char* name = "HS43";
  static void start(Vec x) { x.setZero(); }
  static void bounds(Vec, Vec, Vec gl, Vec gu) { gl.setZero(); gu.setConstant(inf); }
  template <class V> static typename V::Scalar f(const V& x) {
    return sq(x[0]) + sq(x[1]) + 2 * sq(x[2]) + sq(x[3]) - 5 * x[0] - 5 * x[1] - 21 * x[2] + 7 * x[3];
  }
  template <class V> static auto c(const V& x) {
    C<typename V::Scalar> r;
    r << 8 - sq(x[0]) - sq(x[1]) - sq(x[2]) - sq(x[3]) - x[0] + x[1] - x[2] + x[3],
        10 - sq(x[0]) - 2 * sq(x[1]) - sq(x[2]) - 2 * sq(x[3]) + x[0] + x[3],
        5 - 2 * sq(x[0]) - sq(x[1]) - sq(x[2]) - 2 * x[0] + x[1] + x[3];
    return r;
  }
};
struct Hs48 : Dims<5, 2> {
  static constexpr const char* name = "HS48";
  static void start(Vec x) { x << 3, 5, -3, 2, -2; }
  static void bounds(Vec, Vec, Vec gl, Vec gu) { gl.setZero(); gu.setZero(); }
  template <class V> static typename V::Scalar f(const V& x) { return sq(x[0] - 1) + sq(x[1] - x[2]) + sq(x[3] - x[4]); }
  template <class V> static auto c(const V& x) {
    C<typename V::Scalar> r;
    r << x[0] + x[1] + x[2] + x[3] + x[4] - 5, x[2] - 2 * (x[3] + x[4]) + 3;
    return r;
  }
};
struct Hs51 : Dims<5, 3> {
  static constexpr const char* name = "HS51";
  static void start(Vec x) { x << 2.5, 0.5, 2, -1, 0.5; }
  static void bounds(Vec, Vec, Vec gl, Vec gu) { gl.setZero(); gu.setZero(); }
  template <class V> static typename V::Scalar f(const V& x) { return sq(x[0] - x[1]) + sq(x[1] + x[2] - 2) + sq(x[3] - 1) + sq(x[4] - 1); }
  template <class V> static auto c(const V& x) {
    C<typename V::Scalar> r;
    r << x[0] + 3 * x[1] - 4, x[2] + x[3] - 2 * x[4], x[1] - x[4];
    return r;
  }
};
struct Hs60 : Dims<3, 1> {
  static constexpr const char* name = "HS60";
  static void start(Vec x) { x.setConstant(2); }
  static void bounds(Vec xl, Vec xu, Vec gl, Vec gu) { xl.setConstant(-10); xu.setConstant(10); gl << 0; gu << 0; }
  template <class V> static typename V::Scalar f(const V& x) { return sq(x[0] - 1) + sq(x[0] - x[1]) + sq(sq(x[1] - x[2])); }
  template <class V> static auto c(const V& x) {
    return C<typename V::Scalar>(x[0] * (1 + sq(x[1])) + sq(sq(x[2])) - 4 - 3 * std::sqrt(2.0));
  }
};
struct Hs65 : Dims<3, 1> {
  static constexpr const char* name = "HS65";
  static void start(Vec x) { x << -5, 5, 0; }
  static void bounds(Vec xl, Vec xu, Vec gl, Vec gu) { xl << -4.5, -4.5, -5; xu << 4.5, 4.5, 5; gl << 0; gu << inf; }
  template <class V> static typename V::Scalar f(const V& x) { return sq(x[0] - x[1]) + sq(x[0] + x[1] - 10) / 9 + sq(x[2] - 5); }
  template <class V> static auto c(const V& x) { return C<typename V::Scalar>(48 - sq(x[0]) - sq(x[1]) - sq(x[2])); }
};
struct Hs71 : Dims<4, 2> {
  static constexpr const char* name = "HS71";
  static void start(Vec x) { x << 1, 5, 5, 1; }
  static void bounds(Vec xl, Vec xu, Vec gl, Vec gu) { xl.setConstant(1); xu.setConstant(5); gl << 25, 40; gu << inf, 40; }
  template <class V> static typename V::Scalar f(const V& x) { return x[0] * x[3] * (x[0] + x[1] + x[2]) + x[2]; }
  template <class V> static auto c(const V& x) {
    C<typename V::Scalar> r;
    r << x[0] * x[1] * x[2] * x[3], sq(x[0]) + sq(x[1]) + sq(x[2]) + sq(x[3]);
    return r;
  }
};
struct Hs76 : Dims<4, 3> {
  static constexpr const char* name = "HS76";
  static void start(Vec x) { x.setConstant(0.5); }
  static void bounds(Vec xl, Vec, Vec gl, Vec gu) { xl.setZero(); gl.setZero(); gu.setConstant(inf); }
  template <class V> static typename V::Scalar f(const V& x) {
    return sq(x[0]) + 0.5 * sq(x[1]) + sq(x[2]) + 0.5 * sq(x[3]) - x[0] * x[2] + x[2] * x[3] - x[0] - 3 * x[1] + x[2] - x[3];
  }
  template <class V> static auto c(const V& x) {
    C<typename V::Scalar> r;
    r << 5 - x[0] - 2 * x[1] - x[2] - x[3], 4 - 3 * x[0] - x[1] - 2 * x[2] + x[3], x[1] + 4 * x[2] - 1.5;
    return r;
  }
};
struct Hs77 : Dims<5, 2> {
  static constexpr const char* name = "HS77";
  static void start(Vec x) { x.setConstant(2); }
  static void bounds(Vec, Vec, Vec gl, Vec gu) { gl.setZero(); gu.setZero(); }
  template <class V> static typename V::Scalar f(const V& x) {
    return sq(x[0] - 1) + sq(x[0] - x[1]) + sq(x[2] - 1) + sq(sq(x[3] - 1)) + sq(x[4] - 1) * sq(sq(x[4] - 1));
  }
  template <class V> static auto c(const V& x) {
    C<typename V::Scalar> r;
    r << sq(x[0]) * x[3] + sin(x[3] - x[4]) - 2 * std::sqrt(2.0), x[1] + sq(sq(x[2])) * sq(x[3]) - 8 - std::sqrt(2.0);
    return r;
  }
};
struct Hs78 : Dims<5, 3> {
  static constexpr const char* name = "HS78";
  static void start(Vec x) { x << -2, 1.5, 2, -1, -1; }
  static void bounds(Vec, Vec, Vec gl, Vec gu) { gl.setZero(); gu.setZero(); }
  template <class V> static typename V::Scalar f(const V& x) { return x[0] * x[1] * x[2] * x[3] * x[4]; }
  template <class V> static auto c(const V& x) {
    C<typename V::Scalar> r;
    r << sq(x[0]) + sq(x[1]) + sq(x[2]) + sq(x[3]) + sq(x[4]) - 10, x[1] * x[2] - 5 * x[3] * x[4],
        x[0] * x[0] * x[0] + x[1] * x[1] * x[1] + 1;
    return r;
  }
};
struct Hs79 : Dims<5, 3> {
  static constexpr const char* name = "HS79";
  static void start(Vec x) { x.setConstant(2); }
  static void bounds(Vec, Vec, Vec gl, Vec gu) { gl.setZero(); gu.setZero(); }
  template <class V> static typename V::Scalar f(const V& x) {
    return sq(x[0] - 1) + sq(x[0] - x[1]) + sq(x[1] - x[2]) + sq(sq(x[2] - x[3])) + sq(sq(x[3] - x[4]));
  }
  template <class V> static auto c(const V& x) {
    C<typename V::Scalar> r;
    r << x[0] + sq(x[1]) + x[2] * x[2] * x[2] - 2 - 3 * std::sqrt(2.0), x[1] - sq(x[2]) + x[3] + 2 - 2 * std::sqrt(2.0),
        x[0] * x[4] - 2;
    return r;
  }
};
struct Hs100 : Dims<7, 4> {
  static constexpr const char* name = "HS100";
  static void start(Vec x) { x << 1, 2, 0, 4, 0, 1, 1; }
  static void bounds(Vec, Vec, Vec gl, Vec gu) { gl.setZero(); gu.setConstant(inf); }
  template <class V> static typename V::Scalar f(const V& x) {
    return sq(x[0] - 10) + 5 * sq(x[1] - 12) + sq(sq(x[2])) + 3 * sq(x[3] - 11) + 10 * sq(x[4] * x[4] * x[4]) + 7 * sq(x[5]) +
           sq(sq(x[6])) - 4 * x[5] * x[6] - 10 * x[5] - 8 * x[6];
  }
  template <class V> static auto c(const V& x) {
    C<typename V::Scalar> r;
    r << 127 - 2 * sq(x[0]) - 3 * sq(sq(x[1])) - x[2] - 4 * sq(x[3]) - 5 * x[4],
        282 - 7 * x[0] - 3 * x[1] - 10 * sq(x[2]) - x[3] + x[4], 196 - 23 * x[0] - sq(x[1]) - 6 * sq(x[5]) + 8 * x[6],
        -4 * sq(x[0]) - sq(x[1]) + 3 * x[0] * x[1] - 2 * sq(x[2]) - 5 * x[5] + 11 * x[6];
    return r;
  }
};
struct Hs113 : Dims<10, 8> {
  static constexpr const char* name = "HS113";
  static void start(Vec x) { x << 2, 3, 5, 5, 1, 2, 7, 3, 6, 10; }
  static void bounds(Vec, Vec, Vec gl, Vec gu) { gl.setZero(); gu.setConstant(inf); }
  template <class V> static typename V::Scalar f(const V& x) {
    return sq(x[0]) + sq(x[1]) + x[0] * x[1] - 14 * x[0] - 16 * x[1] + sq(x[2] - 10) + 4 * sq(x[3] - 5) + sq(x[4] - 3) +
           2 * sq(x[5] - 1) + 5 * sq(x[6]) + 7 * sq(x[7] - 11) + 2 * sq(x[8] - 10) + sq(x[9] - 7) + 45;
  }
  template <class V> static auto c(const V& x) {
    C<typename V::Scalar> r;
    r << 105 - 4 * x[0] - 5 * x[1] + 3 * x[6] - 9 * x[7], -10 * x[0] + 8 * x[1] + 17 * x[6] - 2 * x[7],
        8 * x[0] - 2 * x[1] - 5 * x[8] + 2 * x[9] + 12, -3 * sq(x[0] - 2) - 4 * sq(x[1] - 3) - 2 * sq(x[2]) + 7 * x[3] + 120,
        -5 * sq(x[0]) - 8 * x[1] - sq(x[2] - 6) + 2 * x[3] + 40, -0.5 * sq(x[0] - 8) - 2 * sq(x[1] - 4) - 3 * sq(x[4]) + x[5] + 30,
        -sq(x[0]) - 2 * sq(x[1] - 2) + 2 * x[0] * x[1] - 14 * x[4] + 6 * x[5], 3 * x[0] - 6 * x[1] - 12 * sq(x[8] - 8) + 7 * x[9];
    return r;
  }
};
struct Hs118 : Dims<15, 17> {
  static constexpr const char* name = "HS118";
  static void start(Vec x) { x << 20, 55, 15, 20, 60, 20, 20, 60, 20, 20, 60, 20, 20, 60, 20; }
  static void bounds(Vec xl, Vec xu, Vec gl, Vec gu) {
    xl << 8, 43, 3, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0;
    xu << 21, 57, 16, 90, 120, 60, 90, 120, 60, 90, 120, 60, 90, 120, 60;
    for (int j = 0; j < 4; ++j) {
      gl.segment(3 * j, 3).setZero();
      gu.segment(3 * j, 3) << 13, 14, 13;
    }
    gl.tail(5) << 60, 50, 70, 85, 100;
    gu.tail(5).setConstant(inf);
  }
  template <class V> static typename V::Scalar f(const V& x) {
    typename V::Scalar s = 0 * x[0];
    for (int k = 0; k < 5; ++k)
      s += 2.3 * x[3 * k] + 0.0001 * sq(x[3 * k]) + 1.7 * x[3 * k + 1] + 0.0001 * sq(x[3 * k + 1]) + 2.2 * x[3 * k + 2] +
           0.00015 * sq(x[3 * k + 2]);
    return s;
  }
  template <class V> static auto c(const V& x) {
    C<typename V::Scalar> r;
    for (int j = 0; j < 4; ++j)
      for (int i = 0; i < 3; ++i) r[3 * j + i] = x[3 * (j + 1) + i] - x[3 * j + i] + 7;
    for (int k = 0; k < 5; ++k) r[12 + k] = x[3 * k] + x[3 * k + 1] + x[3 * k + 2];
    return r;
  }
};

template <class P> HsCase hs_case(double optimum) {
  return {P::name, optimum, [] { return std::unique_ptr<Nlp>(new AdNlp<P>()); }};
}
}  // namespace

const std::vector<HsCase>& hock_schittkowski() {
  static const std::vector<HsCase> cases = {
      hs_case<Hs6>(0.0),
      hs_case<Hs7>(-std::sqrt(3.0)),
      hs_case<Hs9>(-0.5),
      hs_case<Hs10>(-1.0),
      hs_case<Hs11>(-8.498464223),
      hs_case<Hs12>(-30.0),
      hs_case<Hs14>(9.0 - 2.875 * std::sqrt(7.0)),
      hs_case<Hs21>(-99.96),
      hs_case<Hs27>(0.04),
      hs_case<Hs28>(0.0),
      hs_case<Hs35>(1.0 / 9.0),
      hs_case<Hs39>(-1.0),
      hs_case<Hs40>(-0.25),
      hs_case<Hs42>(28.0 - 10.0 * std::sqrt(2.0)),
      hs_case<Hs43>(-44.0),
      hs_case<Hs48>(0.0),
      hs_case<Hs51>(0.0),
      hs_case<Hs60>(0.03256820025),
      hs_case<Hs65>(0.9535288567),
      hs_case<Hs71>(17.0140173),
      hs_case<Hs76>(-4.681818181),
      hs_case<Hs77>(0.24150513),
      hs_case<Hs78>(-2.91970041),
      hs_case<Hs79>(0.0787768209),
      hs_case<Hs100>(680.6300573),
      hs_case<Hs113>(24.3062091),
      hs_case<Hs118>(664.8204500),
  };
  return cases;
}

}  // namespace springbok::solver::suite
