#pragma once
// Exact derivatives of any function templated on its scalar, by forward-mode
// automatic differentiation (Eigen's AutoDiffScalar, fixed size: no heap). First
// derivatives: one pass with N directions. Second derivatives: nested AutoDiff,
// the Hessian of a weighted sum of outputs (what an SQP's Lagrangian needs).
#include <Eigen/Core>
// AutoDiff needs Eigen/Core first.
#include <unsupported/Eigen/AutoDiff>

namespace springbok::model::ad {

template <int N> using Dual = Eigen::AutoDiffScalar<Eigen::Matrix<double, N, 1>>;
template <int N> using Dual2 = Eigen::AutoDiffScalar<Eigen::Matrix<Dual<N>, N, 1>>;

/// Value and Jacobian of y = f(x), f: R^N -> R^M, `f` a generic lambda
/// `(const Eigen::Matrix<S, N, 1>&) -> Eigen::Matrix<S, M, 1>`.
template <int M, int N, class F>
void jacobian(F&& f, const Eigen::Matrix<double, N, 1>& x, Eigen::Matrix<double, M, 1>& y, Eigen::Matrix<double, M, N>& J) {
  Eigen::Matrix<Dual<N>, N, 1> xd;
  for (int i = 0; i < N; ++i) xd[i] = Dual<N>(x[i], N, i);
  const Eigen::Matrix<Dual<N>, M, 1> yd = f(xd);
  for (int r = 0; r < M; ++r) {
    y[r] = yd[r].value();
    J.row(r) = yd[r].derivatives().transpose();
  }
}

/// Hessian of w . f(x) with respect to x.
template <int M, int N, class F>
Eigen::Matrix<double, N, N> weighted_hessian(F&& f, const Eigen::Matrix<double, N, 1>& x, const Eigen::Matrix<double, M, 1>& w) {
  Eigen::Matrix<Dual2<N>, N, 1> xd;
  for (int i = 0; i < N; ++i) {
    Eigen::Matrix<Dual<N>, N, 1> seed = Eigen::Matrix<Dual<N>, N, 1>::Constant(Dual<N>(0.0, Eigen::Matrix<double, N, 1>::Zero()));
    seed[i] = Dual<N>(1.0, Eigen::Matrix<double, N, 1>::Zero());
    xd[i] = Dual2<N>(Dual<N>(x[i], N, i), seed);
  }
  const Eigen::Matrix<Dual2<N>, M, 1> yd = f(xd);
  Eigen::Matrix<double, N, N> H = Eigen::Matrix<double, N, N>::Zero();
  for (int r = 0; r < M; ++r)
    for (int j = 0; j < N; ++j) H.row(j) += w[r] * yd[r].derivatives()[j].derivatives().transpose();
  return H;
}

}  // namespace springbok::model::ad
