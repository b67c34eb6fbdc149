// The forward scalars ad::Dual and ad::Dual2 against the Eigen AutoDiffScalar passes
// they replace (bit for bit: values, Jacobians, weighted Hessians) and against central
// differences of the exact gradient.
#include <gtest/gtest.h>

#include <random>

#include <Eigen/Core>
// The references (AutoDiff needs Eigen/Core first).
#include <unsupported/Eigen/AutoDiff>

#include "springbok/model/actuator.hpp"
#include "springbok/model/autodiff.hpp"
#include "springbok/model/leg_model.hpp"
#include "test_leg.hpp"

namespace springbok::model::ad {
namespace {

using Vec4 = Eigen::Matrix<double, 4, 1>;

// Every operation Dual2 has, each mix of operand kinds (active, constant S(c), double,
// int), the functions the model uses and a branch on a comparison.
template <class S>
Eigen::Matrix<S, 9, 1> every_operation(const Eigen::Matrix<S, 4, 1>& x) {
  using std::cos;
  using std::exp;
  using std::log;
  using std::sin;
  using std::sqrt;
  const S c(1.7);
  Eigen::Matrix<S, 9, 1> y;
  y[0] = x[0] * x[1] + c * x[2] - x[3] / x[1] + 2.0 * x[0] - x[1] * 3 + 0.5;
  y[1] = x[0] / c + x[1] / 4.0 + 2.5 / x[2] + c / x[3] - (1.0 - x[0]) + (c - x[1]) * (x[2] - c);
  y[2] = sqrt(x[0] * x[0] + x[1] * x[1] + 1.0) * sin(x[2]) * cos(x[3]);
  y[3] = exp(x[0] * 0.3) * log(x[1] * x[1] + 2.0) - smooth_sign<S>(x[2] * 0.8) * x[3];
  S acc = x[0];
  acc += x[1];
  acc -= c;
  acc *= x[2];
  acc /= x[3] + 5.0;
  acc += 1.0;
  acc *= 2.0;
  acc /= 3.0;
  acc -= 0.25;
  y[4] = acc;
  y[5] = x[0] > x[1] ? x[0] * x[2] : x[1] * x[3];  // a branch: piecewise smooth
  y[6] = -x[0] + x.squaredNorm() + (x.head(2).transpose() * x.tail(2))(0);
  y[7] = c * c + S(2.0) / x[0];  // constants only, then a constant over an active value
  y[8] = S(3.0);                 // no derivatives at all
  return y;
}

// The references: Eigen's AutoDiffScalar, the first-order pass this header used
// before, and nested AutoDiffScalar, the Hessian pass it used before.
template <int N> using EigenDual = Eigen::AutoDiffScalar<Eigen::Matrix<double, N, 1>>;
template <int N> using Nested = Eigen::AutoDiffScalar<Eigen::Matrix<EigenDual<N>, N, 1>>;
template <int M, int N, class F>
Eigen::Matrix<double, M, N> eigen_jacobian(F&& f, const Eigen::Matrix<double, N, 1>& x) {
  Eigen::Matrix<EigenDual<N>, N, 1> xd;
  for (int i = 0; i < N; ++i) xd[i] = EigenDual<N>(x[i], N, i);
  const Eigen::Matrix<EigenDual<N>, M, 1> yd = f(xd);
  Eigen::Matrix<double, M, N> J;
  for (int r = 0; r < M; ++r) J.row(r) = yd[r].derivatives().transpose();
  return J;
}
template <int M, int N, class F>
Eigen::Matrix<double, N, N> nested_weighted_hessian(F&& f, const Eigen::Matrix<double, N, 1>& x,
                                                    const Eigen::Matrix<double, M, 1>& w) {
  Eigen::Matrix<Nested<N>, N, 1> xd;
  for (int i = 0; i < N; ++i) {
    Eigen::Matrix<EigenDual<N>, N, 1> seed =
        Eigen::Matrix<EigenDual<N>, N, 1>::Constant(EigenDual<N>(0.0, Eigen::Matrix<double, N, 1>::Zero()));
    seed[i] = EigenDual<N>(1.0, Eigen::Matrix<double, N, 1>::Zero());
    xd[i] = Nested<N>(EigenDual<N>(x[i], N, i), seed);
  }
  const Eigen::Matrix<Nested<N>, M, 1> yd = f(xd);
  Eigen::Matrix<double, N, N> H = Eigen::Matrix<double, N, N>::Zero();
  for (int r = 0; r < M; ++r)
    for (int j = 0; j < N; ++j) H.row(j) += w[r] * yd[r].derivatives()[j].derivatives().transpose();
  return H;
}

// Dual2 against the nested reference, ad::jacobian (Dual) and Dual2's Jacobian against
// Eigen's first-order AutoDiffScalar, every bit.
template <int M, int N, class F>
void expect_same_bits_as_nested(F f, const Eigen::Matrix<double, N, 1>& x, const Eigen::Matrix<double, M, 1>& w) {
  Eigen::Matrix<double, M, 1> y1, y2;
  Eigen::Matrix<double, M, N> J1, J2;
  Eigen::Matrix<double, N, N> H;
  jacobian<M, N>(f, x, y1, J1);
  jacobian_and_weighted_hessian<M, N>(f, x, w, y2, J2, H);
  const Eigen::Matrix<double, N, N> H_nested = nested_weighted_hessian<M, N>(f, x, w);
  const Eigen::Matrix<double, M, N> J_eigen = eigen_jacobian<M, N>(f, x);
  int differing = 0;
  for (int r = 0; r < M; ++r) {
    differing += y1[r] != y2[r];
    for (int j = 0; j < N; ++j) differing += (J1(r, j) != J2(r, j)) + (J1(r, j) != J_eigen(r, j));
  }
  for (int j = 0; j < N; ++j)
    for (int i = 0; i < N; ++i) differing += H(j, i) != H_nested(j, i);
  EXPECT_EQ(differing, 0) << "Dual2 H\n" << H << "\nnested H\n" << H_nested << "\nH - nested\n" << H - H_nested;
}

Vec4 point(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(0.5, 2.0);
  return Vec4(u(rng), u(rng), u(rng), u(rng));
}

TEST(AutoDiff, DualAndDual2EqualEigensAutoDiffBitForBit) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 20; ++trial) {
    Eigen::Matrix<double, 9, 1> w;
    for (int r = 0; r < 9; ++r) w[r] = u(rng);
    const Vec4 x = point(rng);
    expect_same_bits_as_nested<9, 4>([](const auto& v) { return every_operation(v); }, x, w);
    Eigen::Matrix<double, 9, 1> y;
    Eigen::Matrix<double, 9, 4> J;
    jacobian<9, 4>([](const auto& v) { return every_operation(v); }, x, y, J);
    // The double path differs in the last bits only: Eigen vectorises its sums.
    EXPECT_TRUE(y.isApprox(every_operation<double>(x), 1e-14));
  }
}

// The model's inverse dynamics with friction (tanh), the actuator current and the
// kinematics (sin, cos): what the take-off's node quantities are made of.
template <class S>
Eigen::Matrix<S, 7, 1> leg_outputs(const Model& m, const Eigen::Matrix<S, 11, 1>& x) {
  DataTpl<S> d;
  const Vec3T<S> q = x.template segment<3>(0), v = x.template segment<3>(3), a = x.template segment<3>(6);
  const Vec2T<S> f = x.template segment<2>(9);
  const Vec3T<S> tau = inverse_dynamics<S>(m, q, v, a, f, d);
  Eigen::Matrix<S, 7, 1> y;
  y << tau, current_for_torque<S>(m, 0, tau[1], v[1], a[1]), current_for_torque<S>(m, 1, tau[2], v[2], a[2]),
      (d.kin.J_tip * a + d.kin.Jdot_v_tip);
  return y;
}

TEST(AutoDiff, DualAndDual2EqualEigensAutoDiffOnTheLegModel) {
  const Model m = testing::shipped_leg();
  testing::RandomLegStates gen(13);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 10; ++trial) {
    Eigen::Matrix<double, 11, 1> x;
    x << gen.q(), gen.v(), gen.v(), 30.0 * u(gen.rng), 200.0 + 100.0 * u(gen.rng);
    Eigen::Matrix<double, 7, 1> w;
    for (int r = 0; r < 7; ++r) w[r] = u(gen.rng);
    expect_same_bits_as_nested<7, 11>([&](const auto& xx) { return leg_outputs(m, xx); }, x, w);
  }
}

// Central differences of the exact gradient: truncation ~h^2 |g'''| / 6 and rounding
// ~eps |g| / h; with h = 1e-6 and derivatives of order 1-10 both are ~1e-10, so 1e-7
// relative to the largest entry separates a correct Hessian from a wrong one (O(1)).
constexpr double kStep = 1e-6;
constexpr double kRelTol = 1e-7;

template <int M, int N, class F>
void expect_hessian_matches_differences(F f, const Eigen::Matrix<double, N, 1>& x, const Eigen::Matrix<double, M, 1>& w) {
  const Eigen::Matrix<double, N, N> H = weighted_hessian<M, N>(f, x, w);
  EXPECT_LE((H - H.transpose()).cwiseAbs().maxCoeff(), 1e-14 * std::max(1.0, H.cwiseAbs().maxCoeff()));
  auto gradient = [&](const Eigen::Matrix<double, N, 1>& xx) {
    Eigen::Matrix<double, M, 1> y;
    Eigen::Matrix<double, M, N> J;
    jacobian<M, N>(f, xx, y, J);
    return Eigen::Matrix<double, N, 1>(J.transpose() * w);
  };
  Eigen::Matrix<double, N, N> H_fd;
  for (int i = 0; i < N; ++i) {
    Eigen::Matrix<double, N, 1> xp = x, xm = x;
    xp[i] += kStep;
    xm[i] -= kStep;
    H_fd.col(i) = (gradient(xp) - gradient(xm)) / (2 * kStep);
  }
  EXPECT_LE((H - H_fd).cwiseAbs().maxCoeff(), kRelTol * std::max(1.0, H_fd.cwiseAbs().maxCoeff())) << "AD\n"
                                                                                                  << H << "\nFD\n"
                                                                                                  << H_fd;
}

TEST(AutoDiff, Dual2HessianMatchesDifferencesOfTheGradient) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 20; ++trial) {
    Eigen::Matrix<double, 9, 1> w;
    for (int r = 0; r < 9; ++r) w[r] = u(rng);
    expect_hessian_matches_differences<9, 4>([](const auto& v) { return every_operation(v); }, point(rng), w);
    // Each output alone: a sum can hide a wrong term.
    for (int r = 0; r < 9; ++r)
      expect_hessian_matches_differences<9, 4>([](const auto& v) { return every_operation(v); }, point(rng),
                                               Eigen::Matrix<double, 9, 1>::Unit(r));
  }
}

TEST(AutoDiff, Dual2OfAConstantOutputHasZeroDerivatives) {
  Eigen::Matrix<double, 9, 1> y;
  Eigen::Matrix<double, 9, 4> J;
  Eigen::Matrix<double, 4, 4> H;
  const Eigen::Matrix<double, 9, 1> w = Eigen::Matrix<double, 9, 1>::Unit(8);
  jacobian_and_weighted_hessian<9, 4>([](const auto& v) { return every_operation(v); }, Vec4(1, 2, 3, 4), w, y, J, H);
  EXPECT_EQ(y[8], 3.0);
  EXPECT_TRUE(J.row(8).isZero(0.0));
  EXPECT_TRUE(H.isZero(0.0));
}

}  // namespace
}  // namespace springbok::model::ad
