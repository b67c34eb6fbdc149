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

void StageElimination::resize(int m_max, int num_u, int num_z, ViewArena& arena) {
  nu = num_u;
  nz = num_z;
  arena.place(G, m_max, nu + nz);
  arena.place(E, m_max, m_max);
  arena.place(T, nu, nz);
  arena.place(N, nu, nu);
  arena.place(Tg, nu, m_max);
  arena.place(Y, nu, nu + nz + m_max);
  arena.place(scale, nu);
  if (arena.counting) return;
  perm.assign(nu, 0);
  used_z.assign(nz, 0);
  scale.setOnes();
  m = rank_u = rank_z = 0;
}

void StageElimination::run(ConstVec u_scale) {
  const int cols = nu + nz;
  E.topLeftCorner(m, m).setIdentity();
  for (int j = 0; j < nu; ++j) perm[j] = j;
  scale = u_scale;
  std::fill(used_z.begin(), used_z.end(), 0);
  const double tol = m > 0 && cols > 0 ? kRankTolerance * G.topRows(m).cwiseAbs().maxCoeff() : 0.0;
  auto swap_rows = [&](int i, int j) {
    if (i == j) return;
    G.row(i).swap(G.row(j));
    E.row(i).head(m).swap(E.row(j).head(m));
  };
  auto eliminate_below = [&](int row, int col) {
    for (int i = row + 1; i < m; ++i) {
      const double f = G(i, col) / G(row, col);
      if (f == 0.0) continue;
      G.row(i).head(cols) -= f * G.row(row).head(cols);
      E.row(i).head(m) -= f * E.row(row).head(m);
      G(i, col) = 0.0;
    }
  };
  // Controls first (complete pivoting): these rows fix u given z.
  rank_u = 0;
  for (; rank_u < std::min(m, nu); ++rank_u) {
    const int j = rank_u;
    int pi = 0, pj = 0;
    double best = 0.0, best_scaled = 0.0;
    for (int c = j; c < nu; ++c)
      for (int i = j; i < m; ++i) {
        const double a = std::abs(G(i, c));
        if (a > tol && a * scale[c] > best_scaled) best_scaled = a * scale[c], best = a, pi = i - j, pj = c - j;
      }
    if (!(best > tol)) break;
    swap_rows(j, j + pi);
    if (pj != 0) {
      G.col(j).swap(G.col(j + pj));
      std::swap(perm[j], perm[j + pj]);
      std::swap(scale[j], scale[j + pj]);
    }
    eliminate_below(j, j);
  }
  // Rows without controls: an independent subset constrains z, the rest is redundant.
  rank_z = 0;
  for (; rank_u + rank_z < m; ++rank_z) {
    const int row = rank_u + rank_z;
    double best = tol;
    int bi = -1, bc = -1;
    for (int c = 0; c < nz; ++c) {
      if (used_z[c]) continue;
      for (int i = row; i < m; ++i)
        if (std::abs(G(i, nu + c)) > best) best = std::abs(G(i, nu + c)), bi = i, bc = c;
    }
    if (bi < 0) break;
    swap_rows(row, bi);
    used_z[bc] = 1;
    eliminate_below(row, nu + bc);
  }
  // U1 u_a + U2 u_b + Z1 z = E1 g  =>  u_a = U1^-1 (E1 g - Z1 z - U2 u_b),  v = u_b.
  const int r = rank_u, nv = nu - r;
  auto Yr = Y.topLeftCorner(r, nv + nz + m);
  Yr.leftCols(nv) = G.block(0, r, r, nv);
  Yr.middleCols(nv, nz) = G.block(0, nu, r, nz);
  Yr.rightCols(m) = E.topLeftCorner(r, m);
  G.topLeftCorner(r, r).triangularView<Eigen::Upper>().solveInPlace(Yr);
  T.setZero();
  N.setZero();
  Tg.setZero();
  for (int j = 0; j < r; ++j) {
    N.row(perm[j]).head(nv) = -Yr.row(j).head(nv);
    T.row(perm[j]) = -Yr.row(j).segment(nv, nz);
    Tg.row(perm[j]).head(m) = Yr.row(j).tail(m);
  }
  for (int j = r; j < nu; ++j) N(perm[j], j - r) = 1.0;
}

// u-stationarity  G_u' nu = rho  in the eliminated rows:  U' nu~_1 = rho (permuted),
// nu~_2 = mu on the Gamma rows, 0 on the redundant ones;  nu = E' nu~.
void StageElimination::multipliers(ConstVec rho, ConstVec mu, Vec out, Vec work) const {
  const int r = rank_u;
  for (int j = 0; j < r; ++j) work[j] = rho[perm[j]];
  auto x = work.head(r);
  G.topLeftCorner(r, r).triangularView<Eigen::Upper>().transpose().solveInPlace(x);
  out.head(m).noalias() = E.topLeftCorner(r, m).transpose() * x;
  if (rank_z > 0) out.head(m).noalias() += w().transpose() * mu.head(rank_z);
}

RiccatiKkt::RiccatiKkt(OcpLayout layout, const std::vector<char>& equality_rows, const std::vector<char>& fixed_variables)
    : layout_(std::move(layout)) {
  const int np = layout_.num_parameters;
  const auto stages = layout_.stages.size();
  data_.resize(stages);
  work_.resize(stages);
  equality_.assign(layout_.num_constraints, 0);
  fixed_.assign(layout_.num_variables, 0);
  if (!fixed_variables.empty()) fixed_ = fixed_variables;
  int max_nw = 0;
  for (std::size_t k = 0; k < stages; ++k) {
    const auto& s = layout_.stages[k];
    const int nw = s.nx + s.nu + np, nz = s.nx + np, nz1 = s.nx_next + np, nu = s.nu;
    max_nw = std::max(max_nw, nw);
    data_[k].hessian.setZero(nw, nw);
    data_[k].dynamics_jacobian.setZero(s.nx_next, nw);
    data_[k].path_jacobian.setZero(s.ng, nw);
    Work& w = work_[k];
    w.equality_rows.clear();
    for (int i = 0; i < s.ng; ++i)
      if (!equality_rows.empty() && equality_rows[s.g_offset + i]) w.equality_rows.push_back(i), equality_[s.g_offset + i] = 1;
    // Columns of the elimination: [u | x | p]; a fixed parameter is a row of stage 0.
    w.fixed_columns.clear();
    w.fixed_variables.clear();
    for (int j = 0; j < s.nx + s.nu; ++j)
      if (fixed_[s.x_offset + j]) w.fixed_columns.push_back(j < s.nx ? nu + j : j - s.nx), w.fixed_variables.push_back(s.x_offset + j);
    for (int j = 0; j < np && k == 0; ++j)
      if (fixed_[layout_.p_offset + j]) w.fixed_columns.push_back(nu + s.nx + j), w.fixed_variables.push_back(layout_.p_offset + j);
    has_path_equalities_ = has_path_equalities_ || !w.equality_rows.empty();
    const bool has_next = k + 1 < stages;
    // At most nz_{k+1} independent state constraints come back from the next stage.
    const int m_max = static_cast<int>(w.equality_rows.size() + w.fixed_columns.size()) + (has_next ? nz1 : 0);
    w.m_max = m_max;
    for (int i = 0; i < s.nx_next; ++i) equality_[s.d_offset + i] = 1;
    const int nz1_rows = has_next ? nz1 : 0;
    w.shape = 0;
    for (int j = 1; j < static_cast<int>(std::size(kStageShapes)); ++j)
      if (kStageShapes[j].nz == nz && kStageShapes[j].nu == nu && kStageShapes[j].nz1 == nz1_rows && kStageShapes[j].np == np)
        w.shape = j;
    w.fixed_shape = w.shape;
  }
  // The stage matrices and vectors, all in one arena (counted, then placed).
  const int nz0 = layout_.stages.front().nx + np;
  for (int pass = 0; pass < 2; ++pass) {
    if (pass == 1) arena_.start_placing();
    for (std::size_t k = 0; k < stages; ++k) {
      const auto& s = layout_.stages[k];
      const int nz = s.nx + np, nu = s.nu, nz1 = k + 1 < stages ? s.nx_next + np : 0;
      Work& w = work_[k];
      w.elim.resize(w.m_max, nu, nz, arena_);
      for (MatView* m : {&w.Q, &w.P}) arena_.place(*m, nz, nz);
      for (MatView* m : {&w.S, &w.M, &w.RT}) arena_.place(*m, nu, nz);
      for (MatView* m : {&w.R, &w.L, &w.RN}) arena_.place(*m, nu, nu);
      for (MatView* m : {&w.A, &w.PA}) arena_.place(*m, nz1, nz);
      for (MatView* m : {&w.B, &w.PB}) arena_.place(*m, nz1, nu);
      for (VecView* v : {&w.gz, &w.q, &w.s, &w.z, &w.gamma, &w.mu}) arena_.place(*v, nz);
      for (VecView* v : {&w.gu, &w.r, &w.t, &w.u, &w.v, &w.t0, &w.rt, &w.rho, &w.work}) arena_.place(*v, nu);
      for (VecView* v : {&w.b, &w.h}) arena_.place(*v, nz1);
      for (VecView* v : {&w.g, &w.nu_rows}) arena_.place(*v, w.m_max);
      if (pass == 1 && nz1 > 0) w.A.bottomRightCorner(np, np).setIdentity();  // p_{k+1} = p_k
    }
    elim0_.resize(nz0, nz0, 0, arena_);
  }
  L0_.setZero(nz0, nz0);
  PN0_.setZero(nz0, nz0);
  for (Eigen::VectorXd* v : {&z0_t_, &z0_r_, &z0_v_, &z0_rho_, &z0_work_}) v->setZero(nz0);
  w_.setZero(max_nw);
  hw_.setZero(max_nw);
  check_variables_.setZero(layout_.num_variables);
  check_rows_.setZero(layout_.num_constraints);
  for (Eigen::VectorXd* v : {&sigma_variables_, &ref_d_, &ref_fixed_, &ref_dd_, &ref_dz_, &ref_work_}) v->setZero(layout_.num_variables);
  for (Eigen::VectorXd* v : {&sigma_rows_, &ref_rows_, &ref_dy_, &ref_mult_}) v->setZero(layout_.num_constraints);
}

void RiccatiKkt::use_run_time_size_kernels(bool on) {
  for (Work& w : work_) w.shape = on ? 0 : w.fixed_shape;
}
int RiccatiKkt::stages_on_fixed_size_kernels() const {
  return static_cast<int>(std::count_if(work_.begin(), work_.end(), [](const Work& w) { return w.shape != 0; }));
}

// One stage of the backward recursion, with the stage's sizes (nz, nu, nz_{k+1}) fixed
// at compile time for the shapes of kStageShapes (-1: from the stage's matrices).
template <int Shape>
bool RiccatiKkt::factor_stage(int k, ConstVec sigma_variables, ConstVec sigma_rows) {
  constexpr int NZ = Sizes<Shape>::nz, NU = Sizes<Shape>::nu, NZ1 = Sizes<Shape>::nz1, NP = Sizes<Shape>::np,
                NX1 = Sizes<Shape>::nx1;
  const auto& s = layout_.stages[k];
  const StageData& d = data_[k];
  Work& w = work_[k];
  const int np = NP >= 0 ? NP : layout_.num_parameters, nx = NZ >= 0 ? NZ - NP : s.nx, nu = NU >= 0 ? NU : s.nu;
  const int nx1 = NX1 >= 0 ? NX1 : s.nx_next, pw = nx + nu;  // p's first column in w
  // Stage Hessian reordered from w = (x, u, p) to z = (x, p) and u (coefficient loops:
  // Eigen's block assignments cost ~10% of a pendulum solve at these sizes).
  // With exact rows at this stage (its own, its fixed variables, the next stage's state
  // rows) P's upper triangle is overwritten by its lower one at the end, so the
  // symmetric updates need only their lower triangle (same loops, same bits): e.m > 0.
  const bool mirrored = !w.equality_rows.empty() || !w.fixed_columns.empty() || (w.A.rows() > 0 && work_[k + 1].elim.rank_z > 0);
  const auto& H = d.hessian;
  for (int c = 0; c < nx; ++c) {
    for (int r = 0; r < nx; ++r) w.Q(r, c) = H(r, c);
    for (int r = 0; r < np; ++r) w.Q(nx + r, c) = H(pw + r, c);
    for (int r = 0; r < nu; ++r) w.S(r, c) = H(nx + r, c);
  }
  for (int c = 0; c < np; ++c) {
    for (int r = 0; r < nx; ++r) w.Q(r, nx + c) = H(r, pw + c);
    for (int r = 0; r < np; ++r) w.Q(nx + r, nx + c) = H(pw + r, pw + c);
    for (int r = 0; r < nu; ++r) w.S(r, nx + c) = H(nx + r, pw + c);
  }
  for (int c = 0; c < nu; ++c)
    for (int r = 0; r < nu; ++r) w.R(r, c) = H(nx + r, nx + c);
  for (int j = 0; j < nx; ++j) w.Q(j, j) += delta_ + sigma_variables[s.x_offset + j];
  for (int j = 0; j < nu; ++j) w.R(j, j) += delta_ + sigma_variables[s.x_offset + nx + j];
  for (int j = 0; j < np && k == 0; ++j) w.Q(nx + j, nx + j) += delta_ + sigma_variables[layout_.p_offset + j];
  // Barrier terms of the path inequalities: C' Sigma C, row by row (exact rows have none).
  for (int i = 0; i < s.ng; ++i) {
    const double sigma = sigma_rows[s.g_offset + i];
    if (sigma == 0.0) continue;
    const auto& C = d.path_jacobian;
    for (int j = 0; j < nx; ++j) w.gz[j] = C(i, j);
    for (int j = 0; j < np; ++j) w.gz[nx + j] = C(i, pw + j);
    for (int j = 0; j < nu; ++j) w.gu[j] = C(i, nx + j);
    // Rank-one updates by coefficient loops (Eigen's outer-product dispatch costs more
    // than the flops at these sizes: 2-3% of the take-off solve).
    const int nz = nx + np;
    for (int c = 0; c < nz; ++c) {
      const double zc = w.gz[c];
      for (int r = mirrored ? c : 0; r < nz; ++r) w.Q(r, c) += sigma * w.gz[r] * zc;
      for (int r = 0; r < nu; ++r) w.S(r, c) += sigma * w.gu[r] * zc;
    }
    for (int c = 0; c < nu; ++c) {
      const double uc = w.gu[c];
      for (int r = 0; r < nu; ++r) w.R(r, c) += sigma * w.gu[r] * uc;
    }
  }
  StageElimination& e = w.elim;
  e.m = 0;
  for (int i : w.equality_rows) {
    e.G.row(e.m).head(nu) = d.path_jacobian.row(i).segment(nx, nu);
    e.G.row(e.m).segment(nu, nx) = d.path_jacobian.row(i).head(nx);
    e.G.row(e.m).segment(nu + nx, np) = d.path_jacobian.row(i).tail(np);
    ++e.m;
  }
  for (int c : w.fixed_columns) {
    e.G.row(e.m).head(nu + nx + np).setZero();
    e.G(e.m++, c) = 1.0;
  }
  if (w.A.rows() > 0) {
    const Work& next = work_[k + 1];
    const auto& F = d.dynamics_jacobian;
    for (int c = 0; c < nx; ++c)
      for (int r = 0; r < nx1; ++r) w.A(r, c) = F(r, c);
    for (int c = 0; c < np; ++c)
      for (int r = 0; r < nx1; ++r) w.A(r, nx + c) = F(r, pw + c);
    for (int c = 0; c < nu; ++c)
      for (int r = 0; r < nx1; ++r) w.B(r, c) = F(r, nx + c);
    small_product<false, NZ1, NZ1, NZ>(next.P, w.A, w.PA, 1.0, false);
    small_product<false, NZ1, NZ1, NU>(next.P, w.B, w.PB, 1.0, false);
    if (mirrored)
      small_product<true, NZ, NZ1, NZ, true>(w.A, w.PA, w.Q, 1.0, true);
    else
      small_product<true, NZ, NZ1, NZ>(w.A, w.PA, w.Q, 1.0, true);
    small_product<true, NU, NZ1, NZ>(w.B, w.PA, w.S, 1.0, true);
    small_product<true, NU, NZ1, NU>(w.B, w.PB, w.R, 1.0, true);
    // State constraints of the next stage, Gamma_{k+1} (A z + B u + b) = gamma_{k+1}.
    const int q1 = next.elim.rank_z;
    if (q1 > 0) {
      small_product<false>(next.elim.gamma(), w.B, e.G.block(e.m, 0, q1, nu), 1.0, false);
      small_product<false>(next.elim.gamma(), w.A, e.G.block(e.m, nu, q1, w.A.cols()), 1.0, false);
      e.m += q1;
    }
  }
  // The symmetric updates above filled only the lower triangle where this stage's exact
  // rows mirror P at the end: the two tests of "has exact rows" must agree.
  assert(mirrored == (e.m > 0));
  w.P = w.Q;
  if (e.m == 0) {
    e.rank_u = e.rank_z = 0;
    w.nv = nu;
    if (nu > 0) {
      w.L = w.R;
      if (!cholesky_in_place<NU>(w.L)) return false;
      w.M = w.S;
      lower_solve<NU, NZ>(w.L, w.M);
      small_product<true, NZ, NU, NZ>(w.M, w.M, w.P, -1.0, true);
    }
    return true;
  }
  // u = T z + N v + t0: the stage quadratic in (z, v).
  for (int j = 0; j < nu; ++j) w.work[j] = 1.0 / std::sqrt(std::max(std::abs(w.R(j, j)), 1e-12));
  e.run(w.work);
  const int nv = w.nv = nu - e.rank_u;
  small_product<false, NU, NU, NZ>(w.R, e.T, w.RT, 1.0, false);
  w.RT += w.S;  // S + R T
  small_product<true, NZ, NU, NZ, true>(e.T, w.RT, w.P, 1.0, true);
  small_product<true, NZ, NU, NZ, true>(w.S, e.T, w.P, 1.0, true);
  if (nv > 0) {
    const auto N = e.N.leftCols(nv);
    auto RN = w.RN.leftCols(nv);
    auto L = w.L.topLeftCorner(nv, nv);
    auto M = w.M.topRows(nv);
    small_product<false>(w.R, N, RN, 1.0, false);
    small_product<true>(N, RN, L, 1.0, false);
    if (!cholesky_in_place(L)) return false;
    small_product<true>(N, w.RT, M, 1.0, false);
    lower_solve(L, M);
    small_product<true, -1, -1, -1, true>(M, M, w.P, -1.0, true);
  }
  w.P.triangularView<Eigen::StrictlyUpper>() = w.P.transpose();  // exact symmetry
  return true;
}

// Stage matrices are small (nz, nu ~ 1..20): products use small_product, coefficient
// loops without the blocked GEMM/GEMV dispatch that dominates at these sizes.
bool RiccatiKkt::factor(ConstVec sigma_variables, ConstVec sigma_rows) {
  if (has_path_equalities_) sigma_variables_ = sigma_variables, sigma_rows_ = sigma_rows;
  for (int k = static_cast<int>(layout_.stages.size()) - 1; k >= 0; --k) {
    bool ok = false;
    with_shape(work_[k].shape, [&](auto shape) { ok = factor_stage<decltype(shape)::value>(k, sigma_variables, sigma_rows); });
    if (!ok) return false;
  }
  // Initial augmented state on the null space of its constraints.
  const Work& first = work_.front();
  elim0_.m = first.elim.rank_z;
  if (elim0_.m == 0) {
    nv0_ = static_cast<int>(L0_.rows());
    L0_ = first.P;
    return cholesky_in_place(L0_);
  }
  elim0_.G.topRows(elim0_.m) = first.elim.gamma();
  for (int j = 0; j < elim0_.nu; ++j) z0_work_[j] = 1.0 / std::sqrt(std::max(std::abs(first.P(j, j)), 1e-12));
  elim0_.run(z0_work_);
  nv0_ = elim0_.nu - elim0_.rank_u;
  if (nv0_ == 0) return true;
  const auto N0 = elim0_.N.leftCols(nv0_);
  small_product<false>(first.P, N0, PN0_.leftCols(nv0_), 1.0, false);
  auto L0 = L0_.topLeftCorner(nv0_, nv0_);
  small_product<true>(N0, PN0_.leftCols(nv0_), L0, 1.0, false);
  return cholesky_in_place(L0);
}

// With path equalities the multipliers come from differences of the stage gradients
// (control stationarity), which loses digits when the cost-to-go is large: one step of
// iterative refinement against the Newton matrix restores them, as in SparseKkt.
void RiccatiKkt::solve(ConstVec r_d, ConstVec r_rows, ConstVec r_fixed, Vec dd, Vec dy, Vec dz) {
  solve_once(r_d, r_rows, r_fixed, dd, dy, dz);
  if (!has_path_equalities_) return;
  hessian_times(dd, ref_d_);
  ref_d_ += sigma_variables_.cwiseProduct(dd);
  jacobian_times(dd, ref_rows_);
  for (int i = 0; i < layout_.num_constraints; ++i) {
    ref_rows_[i] = equality_[i] ? r_rows[i] - ref_rows_[i] : sigma_rows_[i] * ref_rows_[i];
    ref_mult_[i] = equality_[i] ? dy[i] : 0.0;
  }
  // ref_rows_ now holds Sigma_r A_I dd on inequality rows: A_I' of it belongs to K dd.
  for (int i = 0; i < layout_.num_constraints; ++i) ref_mult_[i] += equality_[i] ? 0.0 : ref_rows_[i];
  jacobian_transpose_times(ref_mult_, ref_work_);
  ref_d_ = r_d - ref_d_ - ref_work_ - dz;
  for (int i = 0; i < layout_.num_constraints; ++i)
    if (!equality_[i]) ref_rows_[i] = 0.0;
  for (int i = 0; i < layout_.num_variables; ++i) ref_fixed_[i] = fixed_[i] ? r_fixed[i] - dd[i] : 0.0;
  solve_once(ref_d_, ref_rows_, ref_fixed_, ref_dd_, ref_dy_, ref_dz_);
  dd += ref_dd_;
  dy += ref_dy_;
  dz += ref_dz_;
}

template <int Shape>
void RiccatiKkt::backward_stage(int k, ConstVec r_d, ConstVec r_rows, ConstVec r_fixed) {
  constexpr int NZ = Sizes<Shape>::nz, NU = Sizes<Shape>::nu, NZ1 = Sizes<Shape>::nz1;
  const int np = layout_.num_parameters;
  const int last = static_cast<int>(layout_.stages.size()) - 1;
  const auto& s = layout_.stages[k];
  Work& w = work_[k];
  const StageElimination& e = w.elim;
  w.q.head(s.nx) = -r_d.segment(s.x_offset, s.nx);
  if (k == 0)
    w.q.tail(np) = -r_d.tail(np);
  else
    w.q.tail(np).setZero();
  w.r = -r_d.segment(s.x_offset + s.nx, s.nu);
  if (k < last) {
    const Work& next = work_[k + 1];
    w.b.head(s.nx_next) = r_rows.segment(s.d_offset, s.nx_next);
    w.h = next.s;
    small_product<false, NZ1, NZ1, 1>(next.P, w.b, w.h, 1.0, true);
    small_product<true, NZ, NZ1, 1>(w.A, w.h, w.q, 1.0, true);
    small_product<true, NU, NZ1, 1>(w.B, w.h, w.r, 1.0, true);
  }
  w.s = w.q;
  const int nv = w.nv;
  if (e.m == 0) {
    if (nv > 0) {
      w.t = w.r;
      lower_solve<NU, 1>(w.L, w.t);
      small_product<true, NZ, NU, 1>(w.M, w.t, w.s, -1.0, true);
    }
    return;
  }
  int row = 0;
  for (int i : w.equality_rows) w.g[row++] = r_rows[s.g_offset + i];
  for (int i : w.fixed_variables) w.g[row++] = r_fixed[i];
  if (k < last && work_[k + 1].elim.rank_z > 0) {
    const Work& next = work_[k + 1];
    const int q1 = next.elim.rank_z;
    w.g.segment(row, q1) = next.gamma.head(q1);
    small_product<false>(next.elim.gamma(), w.b, w.g.segment(row, q1), -1.0, true);
  }
  const auto g = w.g.head(e.m);
  small_product<false>(e.Tg.leftCols(e.m), g, w.t0, 1.0, false);
  w.rt = w.r;
  small_product<false, NU, NU, 1>(w.R, w.t0, w.rt, 1.0, true);
  small_product<true, NZ, NU, 1>(e.T, w.rt, w.s, 1.0, true);
  small_product<true, NZ, NU, 1>(w.S, w.t0, w.s, 1.0, true);
  if (nv > 0) {
    auto t = w.t.head(nv);
    small_product<true>(e.N.leftCols(nv), w.rt, t, 1.0, false);
    lower_solve(w.L.topLeftCorner(nv, nv), t);
    small_product<true>(w.M.topRows(nv), t, w.s, -1.0, true);
  }
  small_product<false>(e.w(), g, w.gamma.head(e.rank_z), 1.0, false);
}

template <int Shape>
void RiccatiKkt::forward_stage(int k, Vec dd, Vec dy, Vec dz) {
  constexpr int NZ = Sizes<Shape>::nz, NU = Sizes<Shape>::nu, NZ1 = Sizes<Shape>::nz1;
  const int last = static_cast<int>(layout_.stages.size()) - 1;
  const auto& s = layout_.stages[k];
  Work& w = work_[k];
  const StageElimination& e = w.elim;
  const int nv = w.nv;
  if (e.m == 0) {
    if (nv > 0) {
      w.u = -w.t;
      small_product<false, NU, NZ, 1>(w.M, w.z, w.u, -1.0, true);
      lower_transpose_solve<NU, 1>(w.L, w.u);
    }
  } else {
    w.u = w.t0;
    small_product<false, NU, NZ, 1>(e.T, w.z, w.u, 1.0, true);
    if (nv > 0) {
      auto v = w.v.head(nv);
      v = -w.t.head(nv);
      small_product<false>(w.M.topRows(nv), w.z, v, -1.0, true);
      lower_transpose_solve(w.L.topLeftCorner(nv, nv), v);
      small_product<false>(e.N.leftCols(nv), v, w.u, 1.0, true);
    }
    // Multipliers of this stage's rows from its control stationarity.
    w.rho = -w.r;
    small_product<false, NU, NU, 1>(w.R, w.u, w.rho, -1.0, true);
    small_product<false, NU, NZ, 1>(w.S, w.z, w.rho, -1.0, true);
    e.multipliers(w.rho, w.mu, w.nu_rows, w.work);
  }
  dd.segment(s.x_offset, s.nx) = w.z.head(s.nx);
  dd.segment(s.x_offset + s.nx, s.nu) = w.u;
  for (int i = 0; i < s.ng; ++i) dy[s.g_offset + i] = 0.0;
  const int n_eq = static_cast<int>(w.equality_rows.size()), n_fix = static_cast<int>(w.fixed_variables.size());
  for (int j = 0; j < n_eq && e.m > 0; ++j) dy[s.g_offset + w.equality_rows[j]] = w.nu_rows[j];
  for (int j = 0; j < n_fix; ++j) dz[w.fixed_variables[j]] = w.nu_rows[n_eq + j];
  if (k < last) {
    Work& next = work_[k + 1];
    next.z = w.b;
    small_product<false, NZ1, NZ, 1>(w.A, w.z, next.z, 1.0, true);
    small_product<false, NZ1, NU, 1>(w.B, w.u, next.z, 1.0, true);
    // The defect multiplier is minus the costate of x_{k+1}: the cost-to-go gradient
    // plus the next stage's state constraints weighted by their multipliers.
    w.h = next.s;
    small_product<false, NZ1, NZ1, 1>(next.P, next.z, w.h, 1.0, true);
    const int q1 = next.elim.rank_z;
    if (q1 > 0) {
      next.mu.head(q1) = w.nu_rows.segment(n_eq + n_fix, q1);
      small_product<true>(next.elim.gamma(), next.mu.head(q1), w.h, 1.0, true);
    }
    dy.segment(s.d_offset, s.nx_next) = -w.h.head(s.nx_next);
  }
}

void RiccatiKkt::solve_once(ConstVec r_d, ConstVec r_rows, ConstVec r_fixed, Vec dd, Vec dy, Vec dz) {
  dz.setZero();
  const int np = layout_.num_parameters;
  const int last = static_cast<int>(layout_.stages.size()) - 1;
  // Backward: cost-to-go gradient s_k of the equality QP with linear term -r_d, and the
  // right-hand sides gamma_k of the state constraints handed to the previous stage.
  for (int k = last; k >= 0; --k) {
    with_shape(work_[k].shape, [&](auto shape) { backward_stage<decltype(shape)::value>(k, r_d, r_rows, r_fixed); });
  }
  // Forward: z_0 minimises the cost-to-go on its constraints, then the controls.
  Work& first = work_.front();
  if (elim0_.m == 0) {
    first.z = -first.s;
    lower_solve(L0_, first.z);
    lower_transpose_solve(L0_, first.z);
  } else {
    small_product<false>(elim0_.Tg.leftCols(elim0_.m), first.gamma.head(elim0_.m), z0_t_, 1.0, false);
    first.z = z0_t_;
    if (nv0_ > 0) {
      z0_r_ = first.s;
      small_product<false>(first.P, z0_t_, z0_r_, 1.0, true);
      auto v = z0_v_.head(nv0_);
      small_product<true>(elim0_.N.leftCols(nv0_), z0_r_, v, -1.0, false);
      const auto L0 = L0_.topLeftCorner(nv0_, nv0_);
      lower_solve(L0, v);
      lower_transpose_solve(L0, v);
      small_product<false>(elim0_.N.leftCols(nv0_), v, first.z, 1.0, true);
    }
    z0_rho_ = -first.s;
    small_product<false>(first.P, first.z, z0_rho_, -1.0, true);
    elim0_.multipliers(z0_rho_, z0_v_.head(0), first.mu, z0_work_);
  }
  for (int k = 0; k <= last; ++k) {
    with_shape(work_[k].shape, [&](auto shape) { forward_stage<decltype(shape)::value>(k, dd, dy, dz); });
  }
  dd.tail(np) = first.z.tail(np);
}

bool RiccatiKkt::is_convex(ConstVec w_variables, ConstVec w_rows) {
  // Exact fixed variables and rows are constraints of the elimination already.
  for (int i = 0; i < layout_.num_variables; ++i) check_variables_[i] = fixed_[i] ? 0.0 : w_variables[i] - kConvexityMargin;
  for (int i = 0; i < layout_.num_constraints; ++i) check_rows_[i] = equality_[i] ? 0.0 : w_rows[i];
  return factor(check_variables_, check_rows_);
}

// The products with the stage blocks. w = (x_k, u_k, p): with no parameters a
// contiguous segment of d, otherwise gathered into w_ (coefficient loops: Eigen's
// segment assignments cost as much as the products at these sizes).
template <int Shape>
void RiccatiKkt::gather_w(int k, ConstVec d) const {
  constexpr int NW = Sizes<Shape>::nw, NP = Sizes<Shape>::np;
  const int np = NP >= 0 ? NP : layout_.num_parameters, nw = NW >= 0 ? NW : layout_.stages[k].nx + layout_.stages[k].nu + np;
  const int nxu = nw - np, x0 = layout_.stages[k].x_offset, p0 = layout_.p_offset;
  for (int i = 0; i < nxu; ++i) w_[i] = d[x0 + i];
  for (int i = 0; i < np; ++i) w_[nxu + i] = d[p0 + i];
}

// out_w += hw: the stage's part of a product back into the flat vector.
template <int Shape>
void RiccatiKkt::scatter_add_hw(int k, Vec out) const {
  constexpr int NW = Sizes<Shape>::nw, NP = Sizes<Shape>::np;
  const int np = NP >= 0 ? NP : layout_.num_parameters, nw = NW >= 0 ? NW : layout_.stages[k].nx + layout_.stages[k].nu + np;
  const int nxu = nw - np, x0 = layout_.stages[k].x_offset, p0 = layout_.p_offset;
  for (int i = 0; i < nxu; ++i) out[x0 + i] += hw_[i];
  for (int i = 0; i < np; ++i) out[p0 + i] += hw_[nxu + i];
}

template <int Shape>
void RiccatiKkt::hessian_stage(int k, ConstVec d, Vec out) const {
  constexpr int NW = Sizes<Shape>::nw, NP = Sizes<Shape>::np;
  const int np = NP >= 0 ? NP : layout_.num_parameters;
  const auto& s = layout_.stages[k];
  const int nw = NW >= 0 ? NW : s.nx + s.nu + np;
  if (np == 0) {
    small_product<false, NW, NW, 1>(data_[k].hessian, d.segment(s.x_offset, nw), out.segment(s.x_offset, nw), 1.0, true);
    return;
  }
  gather_w<Shape>(k, d);
  small_product<false, NW, NW, 1>(data_[k].hessian, w_.head(nw), hw_.head(nw), 1.0, false);
  scatter_add_hw<Shape>(k, out);
}

template <int Shape>
void RiccatiKkt::jacobian_stage(int k, ConstVec d, Vec out) const {
  constexpr int NW = Sizes<Shape>::nw, NP = Sizes<Shape>::np, NX1 = Sizes<Shape>::nx1;
  const int np = NP >= 0 ? NP : layout_.num_parameters;
  const auto& s = layout_.stages[k];
  const int nw = NW >= 0 ? NW : s.nx + s.nu + np;
  if (np > 0) gather_w<Shape>(k, d);
  const ConstVec w = np > 0 ? ConstVec(w_.head(nw)) : ConstVec(d.segment(s.x_offset, nw));
  small_product<false, -1, NW, 1>(data_[k].path_jacobian, w, out.segment(s.g_offset, s.ng), 1.0, false);
  if (s.nx_next > 0) {
    const int nx1 = NX1 >= 0 ? NX1 : s.nx_next, next_x = layout_.stages[k + 1].x_offset;
    for (int i = 0; i < nx1; ++i) out[s.d_offset + i] = d[next_x + i];
    small_product<false, NX1, NW, 1>(data_[k].dynamics_jacobian, w, out.segment(s.d_offset, nx1), -1.0, true);
  }
}

template <int Shape>
void RiccatiKkt::jacobian_transpose_stage(int k, ConstVec v, Vec out) const {
  constexpr int NW = Sizes<Shape>::nw, NP = Sizes<Shape>::np, NX1 = Sizes<Shape>::nx1;
  const int np = NP >= 0 ? NP : layout_.num_parameters;
  const auto& s = layout_.stages[k];
  const int nw = NW >= 0 ? NW : s.nx + s.nu + np;
  small_product<true, NW, -1, 1>(data_[k].path_jacobian, v.segment(s.g_offset, s.ng), hw_.head(nw), 1.0, false);
  if (s.nx_next > 0) {
    const int nx1 = NX1 >= 0 ? NX1 : s.nx_next, next_x = layout_.stages[k + 1].x_offset;
    small_product<true, NW, NX1, 1>(data_[k].dynamics_jacobian, v.segment(s.d_offset, nx1), hw_.head(nw), -1.0, true);
    for (int i = 0; i < nx1; ++i) out[next_x + i] += v[s.d_offset + i];
  }
  scatter_add_hw<Shape>(k, out);
}

void RiccatiKkt::hessian_times(ConstVec d, Vec out) const {
  out = delta_ * d;
  for (int k = 0; k < static_cast<int>(layout_.stages.size()); ++k)
    with_shape(work_[k].shape, [&](auto shape) { hessian_stage<decltype(shape)::value>(k, d, out); });
}

void RiccatiKkt::jacobian_times(ConstVec d, Vec out) const {
  for (int k = 0; k < static_cast<int>(layout_.stages.size()); ++k)
    with_shape(work_[k].shape, [&](auto shape) { jacobian_stage<decltype(shape)::value>(k, d, out); });
}

void RiccatiKkt::jacobian_transpose_times(ConstVec v, Vec out) const {
  out.setZero();
  for (int k = 0; k < static_cast<int>(layout_.stages.size()); ++k)
    with_shape(work_[k].shape, [&](auto shape) { jacobian_transpose_stage<decltype(shape)::value>(k, v, out); });
}

}  // namespace springbok::solver
