#pragma once
// The stage kernels shared by the Riccati backend's sources (riccati_kkt.cpp,
// stage_elimination.cpp, riccati_products.cpp): constants, the stage shapes with
// fixed-size kernels and the small dense loops.
#include <algorithm>
#include <cassert>
#include <cmath>
#include <iterator>
#include <type_traits>

#include "springbok/solver/qp.hpp"

namespace springbok::solver {

namespace {
constexpr double kConvexityMargin = 1e-8;  // curvature below this counts as singular
// Pivots below this fraction of the largest constraint coefficient count as zero: rows
// that are combinations of others to ~1e6 times the rounding of the elimination are
// redundant (the IP's primal residual then tells whether they were consistent).
constexpr double kRankTolerance = 1e-10;
// Stage shapes (nz = nx + np, nu, nz_{k+1}, np) with kernels of fixed size (Work::shape is
// the index; 0 stands for every other shape, run with sizes from the matrices): the
// double integrator and pendulum (2, 1, 2), the minimum-time problems (3, 1, 3), the
// landing (12, 0, 12) and the take-off (13, 5, 13). At nz ~ 2 the loop and call
// overhead of run-time sizes is most of a stage's cost.
struct StageShape {
  int nz, nu, nz1, np;
};
constexpr StageShape kStageShapes[] = {{-1, -1, -1, -1}, {2, 1, 2, 0}, {3, 1, 3, 1}, {12, 0, 12, 6}, {13, 5, 13, 2}};
// The sizes of shape `Shape` as compile-time constants (-1: run-time).
template <int Shape>
struct Sizes {
  static constexpr int nz = kStageShapes[Shape].nz, nu = kStageShapes[Shape].nu, nz1 = kStageShapes[Shape].nz1,
                       np = kStageShapes[Shape].np, nw = nz >= 0 ? nz + nu : -1, nx1 = nz1 >= 0 ? nz1 - np : -1;
};
// Calls f(std::integral_constant<int, shape>): f runs the kernel instantiated for the shape.
template <class F>
void with_shape(int shape, F&& f) {
  switch (shape) {
    case 1: f(std::integral_constant<int, 1>{}); break;
    case 2: f(std::integral_constant<int, 2>{}); break;
    case 3: f(std::integral_constant<int, 3>{}); break;
    case 4: f(std::integral_constant<int, 4>{}); break;
    default: f(std::integral_constant<int, 0>{}); break;
  }
}

// The kernels below take their sizes at compile time where the caller knows them
// (template argument >= 0: RiccatiKkt's stage kernels for the common stage shapes, see
// kStageShapes) and from the operands otherwise (-1). The loops and their order of
// operations are the same either way, so both give the same bits; fixed sizes let
// the compiler unroll the 1..13-long loops that dominate at these sizes.

// In-place Cholesky (lower triangle) of a small block; false unless positive definite.
// Own loops instead of Eigen's LLT: the reduced sizes change with the ranks found at
// run time, and a block factorisation allocates nothing.
template <int Size = -1, class AMat>
bool cholesky_in_place(AMat&& A) {
  const Eigen::Index n = Size >= 0 ? Size : A.rows();
  for (Eigen::Index j = 0; j < n; ++j) {
    double d = A(j, j);
    for (Eigen::Index p = 0; p < j; ++p) d -= A(j, p) * A(j, p);
    if (!(d > 0.0)) return false;  // also NaN
    d = std::sqrt(d);
    A(j, j) = d;
    for (Eigen::Index i = j + 1; i < n; ++i) {
      double v = A(i, j);
      for (Eigen::Index p = 0; p < j; ++p) v -= A(i, p) * A(j, p);
      A(i, j) = v / d;
    }
  }
  return true;
}

// C = alpha op(A) B (+ C when accumulating), op(A) = A or A': coefficient loops for
// the stage sizes (1..20), where Eigen's product dispatch (lazyProduct included) costs
// more than the flops.
// LowerOnly: only the entries i >= j (of a symmetric result whose upper triangle is
// overwritten by its lower one afterwards), each by the same loop as in a full product.
template <bool TransposeA, int Rows = -1, int Inner = -1, int Cols = -1, bool LowerOnly = false, class AMat, class BMat, class CMat>
void small_product(const AMat& A, const BMat& B, CMat&& C, double alpha, bool accumulate) {
  const Eigen::Index rows = Rows >= 0 ? Rows : (TransposeA ? A.cols() : A.rows());
  const Eigen::Index inner = Inner >= 0 ? Inner : (TransposeA ? A.rows() : A.cols());
  const Eigen::Index cols = Cols >= 0 ? Cols : B.cols();
  for (Eigen::Index j = 0; j < cols; ++j)
    for (Eigen::Index i = LowerOnly ? j : 0; i < rows; ++i) {
      double v = 0.0;
      for (Eigen::Index p = 0; p < inner; ++p) v += (TransposeA ? A(p, i) : A(i, p)) * B(p, j);
      C(i, j) = accumulate ? C(i, j) + alpha * v : alpha * v;
    }
}

// B <- L^-1 B and B <- L^-T B for the lower Cholesky factor L (n x n) and B (n x k):
// own loops, like cholesky_in_place, instead of Eigen's blocked triangular solvers,
// whose dispatch dominates at stage sizes 1..20 (~4% of a pendulum solve).
template <int Size = -1, int Cols = -1, class LMat, class BMat>
void lower_solve(const LMat& L, BMat&& B) {
  const Eigen::Index n = Size >= 0 ? Size : L.rows(), cols = Cols >= 0 ? Cols : B.cols();
  for (Eigen::Index c = 0; c < cols; ++c)
    for (Eigen::Index i = 0; i < n; ++i) {
      double v = B(i, c);
      for (Eigen::Index p = 0; p < i; ++p) v -= L(i, p) * B(p, c);
      B(i, c) = v / L(i, i);
    }
}
template <int Size = -1, int Cols = -1, class LMat, class BMat>
void lower_transpose_solve(const LMat& L, BMat&& B) {
  const Eigen::Index n = Size >= 0 ? Size : L.rows(), cols = Cols >= 0 ? Cols : B.cols();
  for (Eigen::Index c = 0; c < cols; ++c)
    for (Eigen::Index i = n - 1; i >= 0; --i) {
      double v = B(i, c);
      for (Eigen::Index p = i + 1; p < n; ++p) v -= L(p, i) * B(p, c);
      B(i, c) = v / L(i, i);
    }
}
}  // namespace

}  // namespace springbok::solver
