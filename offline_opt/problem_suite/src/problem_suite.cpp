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

// ---- Optimal control: stage functions templated on the scalar, AD for derivatives ----
// Derived supplies cost/dynamics/path of stages k < N; stage N has no control, cost
// or path constraints (terminal conditions are bounds on x_N).
template <class Derived, int NX, int NU, int NP, int NG> class AdOcp : public OcpProblem {
 public:
  static constexpr int NW = NX + NU + NP, NOUT = 1 + NX + NG;
  explicit AdOcp(int stages) : stages_(stages) {}
  int num_stages() const override { return stages_; }
  int num_parameters() const override { return NP; }
  StageDimensions dimensions(int k) const override { return k < stages_ ? StageDimensions{NX, NU, NG} : StageDimensions{NX, 0, 0}; }
  bool evaluate(int k, ConstVec x, ConstVec u, ConstVec p, double& cost, Vec next_state, Vec path) override {
    if (k == stages_) {
      cost = 0.0;
      return true;
    }
    const Eigen::Matrix<double, NOUT, 1> out = stage_outputs(pack(x, u, p));
    cost = out[0];
    next_state = out.template segment<NX>(1);
    path = out.template tail<NG>();
    return true;
  }
  bool evaluate_derivatives(int k, ConstVec x, ConstVec u, ConstVec p, Vec cost_gradient, Mat dynamics_jacobian,
                            Mat path_jacobian) override {
    if (k == stages_) {
      cost_gradient.setZero();
      return true;
    }
    Eigen::Matrix<double, NOUT, 1> y;
    Eigen::Matrix<double, NOUT, NW> J;
    ad::jacobian<NOUT, NW>([this](const auto& w) { return stage_outputs(w); }, pack(x, u, p), y, J);
    cost_gradient = J.row(0).transpose();
    dynamics_jacobian = J.template middleRows<NX>(1);
    path_jacobian = J.template bottomRows<NG>();
    return true;
  }
  bool evaluate_hessian(int k, ConstVec x, ConstVec u, ConstVec p, double cost_weight, ConstVec dynamics_weights,
                        ConstVec path_weights, Mat hessian) override {
    // The combined pass is the one implementation of the Hessian; its first derivatives go unused here.
    Eigen::Matrix<double, NW, 1> cost_gradient;
    Eigen::Matrix<double, NX, NW> dynamics_jacobian;
    Eigen::Matrix<double, NG, NW> path_jacobian;
    return evaluate_derivatives_and_hessian(k, x, u, p, cost_weight, dynamics_weights, path_weights, cost_gradient,
                                            dynamics_jacobian, path_jacobian, hessian);
  }
  bool evaluate_derivatives_and_hessian(int k, ConstVec x, ConstVec u, ConstVec p, double cost_weight, ConstVec dynamics_weights,
                                        ConstVec path_weights, Vec cost_gradient, Mat dynamics_jacobian, Mat path_jacobian,
                                        Mat hessian) override {
    if (k == stages_) {
      cost_gradient.setZero();
      hessian.setZero();
      return true;
    }
    Eigen::Matrix<double, NOUT, 1> w, y;
    w << cost_weight, dynamics_weights, path_weights;
    Eigen::Matrix<double, NOUT, NW> J;
    Eigen::Matrix<double, NW, NW> H;
    ad::jacobian_and_weighted_hessian<NOUT, NW>([this](const auto& v) { return stage_outputs(v); }, pack(x, u, p), w, y, J, H);
    cost_gradient = J.row(0).transpose();
    dynamics_jacobian = J.template middleRows<NX>(1);
    path_jacobian = J.template bottomRows<NG>();
    hessian = H;
    return true;
  }

 protected:
  int stages_;

 private:
  static Eigen::Matrix<double, NW, 1> pack(ConstVec x, ConstVec u, ConstVec p) {
    Eigen::Matrix<double, NW, 1> w;
    w << x, u, p;
    return w;
  }
  // [cost; next state; path] as one vector: one AD pass gives all derivatives.
  template <class W> auto stage_outputs(const W& w) const {
    using S = typename W::Scalar;
    const Eigen::Matrix<S, NX, 1> x = w.template head<NX>();
    const Eigen::Matrix<S, NU, 1> u = w.template segment<NU>(NX);
    const Eigen::Matrix<S, NP, 1> p = w.template tail<NP>();
    const auto& self = static_cast<const Derived&>(*this);
    Eigen::Matrix<S, NOUT, 1> out;
    out[0] = self.cost(x, u, p);
    out.template segment<NX>(1) = self.dynamics(x, u, p);
    out.template tail<NG>() = self.path(x, u, p);
    return out;
  }
};

// Exact zero-order-hold step of the double integrator.
template <class X, class U, class T> Eigen::Matrix<typename X::Scalar, 2, 1> double_integrator_step(const X& x, const U& u, const T& dt) {
  Eigen::Matrix<typename X::Scalar, 2, 1> next;
  next << x[0] + dt * x[1] + 0.5 * dt * dt * u[0], x[1] + dt * u[0];
  return next;
}

class DoubleIntegrator final : public AdOcp<DoubleIntegrator, 2, 1, 0, 0> {
 public:
  DoubleIntegrator(int stages, double u_max) : AdOcp(stages), dt_(1.0 / stages), u_max_(u_max) {}
  std::string name() const override { return "double_integrator_N" + std::to_string(stages_); }
  void stage_bounds(int k, Vec xl, Vec xu, Vec ul, Vec uu, Vec, Vec) const override {
    xl.setConstant(-inf);
    xu.setConstant(inf);
    if (k == 0) xl << 0, 0, xu << 0, 0;
    if (k == stages_) xl << 1, 0, xu << 1, 0;
    ul.setConstant(-u_max_);
    uu.setConstant(u_max_);
  }
  void initial_guess(int k, Vec x, Vec u) const override {
    x << static_cast<double>(k) / stages_, 1.0;
    u.setZero();
  }
  template <class X, class U, class P> typename X::Scalar cost(const X&, const U& u, const P&) const { return 0.5 * dt_ * sq(u[0]); }
  template <class X, class U, class P> auto dynamics(const X& x, const U& u, const P&) const { return double_integrator_step(x, u, dt_); }
  template <class X, class U, class P> auto path(const X&, const U&, const P&) const { return Eigen::Matrix<typename X::Scalar, 0, 1>(); }

 private:
  double dt_, u_max_;
};

class PendulumSwingUp final : public AdOcp<PendulumSwingUp, 2, 1, 0, 0> {
 public:
  PendulumSwingUp(int stages, double horizon_s, double torque_max)
      : AdOcp(stages), horizon_(horizon_s), torque_max_(torque_max), dt_(horizon_s / stages) {}
  std::string name() const override { return "pendulum_swing_up_N" + std::to_string(stages_); }
  void stage_bounds(int k, Vec xl, Vec xu, Vec ul, Vec uu, Vec, Vec) const override {
    xl.setConstant(-inf);
    xu.setConstant(inf);
    if (k == 0) xl << 0, 0, xu << 0, 0;
    if (k == stages_) xl << pi, 0, xu << pi, 0;
    ul.setConstant(-torque_max_);
    uu.setConstant(torque_max_);
  }
  void initial_guess(int k, Vec x, Vec u) const override {
    x << pi * k / stages_, pi / horizon_;
    u.setZero();
  }
  template <class X, class U, class P> typename X::Scalar cost(const X&, const U& u, const P&) const { return 0.5 * dt_ * sq(u[0]); }
  template <class X, class U, class P> auto dynamics(const X& x, const U& u, const P&) const {
    using S = typename X::Scalar;
    // Unit mass and length: theta'' = u - g sin(theta) - b theta'. One RK4 step,
    // written on scalars (nested AutoDiff has no scalar-times-vector).
    auto acceleration = [&](const S& theta, const S& omega) { return S(u[0] - kGravity * sin(theta) - kDamping * omega); };
    const S th = x[0], om = x[1];
    const S a1 = acceleration(th, om);
    const S th2 = th + 0.5 * dt_ * om, om2 = om + 0.5 * dt_ * a1;
    const S a2 = acceleration(th2, om2);
    const S th3 = th + 0.5 * dt_ * om2, om3 = om + 0.5 * dt_ * a2;
    const S a3 = acceleration(th3, om3);
    const S th4 = th + dt_ * om3, om4 = om + dt_ * a3;
    const S a4 = acceleration(th4, om4);
    Eigen::Matrix<S, 2, 1> next;
    next << th + dt_ / 6.0 * (om + 2.0 * om2 + 2.0 * om3 + om4), om + dt_ / 6.0 * (a1 + 2.0 * a2 + 2.0 * a3 + a4);
    return next;
  }
  template <class X, class U, class P> auto path(const X&, const U&, const P&) const { return Eigen::Matrix<typename X::Scalar, 0, 1>(); }

 private:
  static constexpr double kGravity = 9.81, kDamping = 0.1;
  double horizon_, torque_max_, dt_;
};

class MinTimeDoubleIntegrator final : public AdOcp<MinTimeDoubleIntegrator, 2, 1, 1, 1> {
 public:
  MinTimeDoubleIntegrator(int stages, double v_max, double energy_weight)
      : AdOcp(stages), v_max_(v_max), energy_weight_(energy_weight) {}
  std::string name() const override { return "min_time_double_integrator_N" + std::to_string(stages_); }
  void stage_bounds(int k, Vec xl, Vec xu, Vec ul, Vec uu, Vec gl, Vec gu) const override {
    xl.setConstant(-inf);
    xu.setConstant(inf);
    if (k == 0) xl << 0, 0, xu << 0, 0;
    if (k == stages_) xl << 1, 0, xu << 1, 0;
    ul.setConstant(-1.0);
    uu.setConstant(1.0);
    gl.setConstant(-inf);
    gu.setConstant(v_max_);
  }
  void parameter_bounds(Vec lo, Vec hi) const override { lo << 0.5, hi << 10.0; }
  void initial_parameters(Vec p) const override { p << 3.0; }
  void initial_guess(int k, Vec x, Vec u) const override {
    x << static_cast<double>(k) / stages_, 0.5 * v_max_;
    u.setZero();
  }
  template <class X, class U, class P> typename X::Scalar cost(const X&, const U& u, const P& p) const {
    const auto dt = p[0] / stages_;
    return dt + energy_weight_ * 0.5 * dt * sq(u[0]);
  }
  template <class X, class U, class P> auto dynamics(const X& x, const U& u, const P& p) const {
    return double_integrator_step(x, u, p[0] / stages_);
  }
  template <class X, class U, class P> auto path(const X& x, const U&, const P&) const {
    return Eigen::Matrix<typename X::Scalar, 1, 1>(x[1]);
  }

 private:
  double v_max_, energy_weight_;
};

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

std::unique_ptr<OcpProblem> make_double_integrator(int stages, double u_max) {
  return std::make_unique<DoubleIntegrator>(stages, u_max);
}

double double_integrator_discrete_optimum(int stages) {
  // Stationarity makes u_k = a + b c_k with c_k = N - k - 1/2 (the weight of u_k in
  // x_N); a, b follow from v_N = dt sum u_k = 0 and x_N = dt^2 sum c_k u_k = 1.
  const double dt = 1.0 / stages;
  double sc = 0.0, scc = 0.0;
  for (int k = 0; k < stages; ++k) {
    const double c = stages - k - 0.5;
    sc += c;
    scc += c * c;
  }
  Eigen::Matrix2d A;
  A << stages, sc, dt * dt * sc, dt * dt * scc;
  const Eigen::Vector2d ab = A.partialPivLu().solve(Eigen::Vector2d(0.0, 1.0));
  double cost = 0.0;
  for (int k = 0; k < stages; ++k) cost += 0.5 * dt * sq(ab[0] + ab[1] * (stages - k - 0.5));
  return cost;
}

double double_integrator_continuous_optimum(double u_max) {
  // u = 6 - 12 t unless saturated; then u = sat(c (1/2 - t)), saturated for
  // |1/2 - t| > s1, and x(1) = 1 gives s1^2 = 3 (1/4 - 1/u_max).
  if (u_max >= 6.0) return 6.0;
  const double s1 = std::sqrt(3.0 * (0.25 - 1.0 / u_max));
  return u_max * u_max * (0.5 - 2.0 * s1 / 3.0);
}

std::unique_ptr<OcpProblem> make_pendulum_swing_up(int stages, double horizon_s, double torque_max) {
  return std::make_unique<PendulumSwingUp>(stages, horizon_s, torque_max);
}

std::unique_ptr<OcpProblem> make_min_time_double_integrator(int stages, double v_max, double energy_weight) {
  return std::make_unique<MinTimeDoubleIntegrator>(stages, v_max, energy_weight);
}

}  // namespace springbok::solver::suite
