// The interior-point QP against dense references: random strictly convex QPs with a
// planted KKT point, checked by a dense Eigen KKT solve on the active set; the Riccati
// backend against the sparse-LDL' backend on an OCP-structured QP; degenerate and
// infeasible QPs.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <random>

#include "springbok/solver/ocp.hpp"
#include "springbok/solver/qp.hpp"

namespace sqp = springbok::solver;
using Eigen::MatrixXd;
using Eigen::VectorXd;

namespace {

constexpr double inf = sqp::kInfinity;

// A dense QP  min 1/2 d'Hd + g'd,  r_lo <= A d <= r_hi,  d_lo <= d <= d_hi.
struct DenseQp {
  MatrixXd H, A;
  VectorXd g, d_lo, d_hi, r_lo, r_hi;
};

sqp::SparseKkt sparse_kkt(const DenseQp& qp, std::vector<char> fixed_variables = {}) {
  const int n = static_cast<int>(qp.H.rows()), m = static_cast<int>(qp.A.rows());
  std::vector<int> hr, hc, jr, jc;
  for (int j = 0; j < n; ++j)
    for (int i = j; i < n; ++i) hr.push_back(i), hc.push_back(j);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < m; ++i) jr.push_back(i), jc.push_back(j);
  std::vector<char> eq(m);
  for (int i = 0; i < m; ++i) eq[i] = qp.r_lo[i] == qp.r_hi[i];
  sqp::SparseKkt kkt(n, m, hr, hc, jr, jc, eq, std::move(fixed_variables));
  int e = 0;
  for (int j = 0; j < n; ++j)
    for (int i = j; i < n; ++i) kkt.hessian_values()[e++] = qp.H(i, j);
  e = 0;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < m; ++i) kkt.jacobian_values()[e++] = qp.A(i, j);
  return kkt;
}

// Planted solution: x*, an active set with signed multipliers (some zero when
// degenerate), and g chosen so that H x* + g + A' lambda + z = 0.
struct Planted {
  DenseQp qp;
  VectorXd x, lambda, z;
};

Planted random_qp(std::mt19937& rng, int n, int m_eq, int m_in, bool degenerate) {
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  auto rnd = [&](int r, int c) { return MatrixXd(MatrixXd::NullaryExpr(r, c, [&] { return U(rng); })); };
  Planted p;
  const int m = m_eq + m_in;
  const MatrixXd M = rnd(n, n);
  p.qp.H = M.transpose() * M + 0.1 * MatrixXd::Identity(n, n);
  p.qp.A = rnd(m, n);
  p.x = rnd(n, 1);
  const VectorXd Ax = p.qp.A * p.x;
  p.lambda.setZero(m);
  p.z.setZero(n);
  p.qp.r_lo.resize(m);
  p.qp.r_hi.resize(m);
  p.qp.d_lo.resize(n);
  p.qp.d_hi.resize(n);
  for (int i = 0; i < m; ++i) {
    if (i < m_eq) {
      p.qp.r_lo[i] = p.qp.r_hi[i] = Ax[i];
      p.lambda[i] = U(rng);
      continue;
    }
    switch (i % 3) {
      case 0:  // active at the lower side
        p.qp.r_lo[i] = Ax[i];
        p.qp.r_hi[i] = Ax[i] + 1.0;
        p.lambda[i] = (degenerate && i % 2 == 0) ? 0.0 : -(0.5 + std::abs(U(rng)));
        break;
      case 1:  // active at the upper side, no lower side
        p.qp.r_lo[i] = -inf;
        p.qp.r_hi[i] = Ax[i];
        p.lambda[i] = (degenerate && i % 2 == 0) ? 0.0 : 0.5 + std::abs(U(rng));
        break;
      default:  // inactive
        p.qp.r_lo[i] = Ax[i] - 0.5 - std::abs(U(rng));
        p.qp.r_hi[i] = Ax[i] + 0.5 + std::abs(U(rng));
    }
  }
  for (int j = 0; j < n; ++j) {
    if (j % 4 == 0) {  // lower bound active
      p.qp.d_lo[j] = p.x[j];
      p.qp.d_hi[j] = inf;
      p.z[j] = -(0.5 + std::abs(U(rng)));
    } else {
      p.qp.d_lo[j] = p.x[j] - 1.0;
      p.qp.d_hi[j] = p.x[j] + 1.0;
    }
  }
  p.qp.g = -(p.qp.H * p.x + p.qp.A.transpose() * p.lambda + p.z);
  return p;
}

// Dense reference: the equality-constrained QP on the active set, by a full KKT solve.
VectorXd dense_active_set_solution(const Planted& p) {
  const int n = static_cast<int>(p.x.size());
  std::vector<std::pair<VectorXd, double>> rows;
  for (int i = 0; i < p.qp.A.rows(); ++i) {
    const double v = p.qp.A.row(i) * p.x;
    if (v == p.qp.r_lo[i] || v == p.qp.r_hi[i]) rows.emplace_back(p.qp.A.row(i).transpose(), v);
  }
  for (int j = 0; j < n; ++j)
    if (p.x[j] == p.qp.d_lo[j]) rows.emplace_back(VectorXd::Unit(n, j), p.x[j]);
  const int k = static_cast<int>(rows.size());
  MatrixXd K = MatrixXd::Zero(n + k, n + k);
  VectorXd rhs(n + k);
  K.topLeftCorner(n, n) = p.qp.H;
  rhs.head(n) = -p.qp.g;
  for (int r = 0; r < k; ++r) {
    K.block(n + r, 0, 1, n) = rows[r].first.transpose();
    K.block(0, n + r, n, 1) = rows[r].first;
    rhs[n + r] = rows[r].second;
  }
  return K.fullPivLu().solve(rhs).head(n);
}

TEST(InteriorPointQp, RandomConvexQpsMatchDenseReference) {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 20; ++trial) {
    const bool degenerate = trial % 2 == 1;
    const Planted p = random_qp(rng, 10, 2, 6, degenerate);
    sqp::SparseKkt kkt = sparse_kkt(p.qp);
    sqp::InteriorPointQp ip(10, 8);
    // A weakly active constraint has s, z -> 0 together, s ~ z ~ sqrt(mu): the primal
    // error is O(sqrt(tol)) there, so degenerate QPs are solved to mu = 1e-10 and
    // compared at 1e-4 (about 10 sqrt(mu)); nondegenerate ones converge quadratically, error O(tol).
    sqp::QpOptions options;
    options.tolerance = degenerate ? 1e-10 : 1e-9;
    const double primal_tol = degenerate ? 1e-4 : 1e-7, dual_tol = degenerate ? 1e-3 : 1e-6;
    ASSERT_EQ(ip.solve(kkt, p.qp.g, p.qp.d_lo, p.qp.d_hi, p.qp.r_lo, p.qp.r_hi, options), sqp::QpStatus::solved) << "trial " << trial;
    const VectorXd reference = dense_active_set_solution(p);
    EXPECT_LE((reference - p.x).lpNorm<Eigen::Infinity>(), 1e-10);  // the reference reproduces the plant
    EXPECT_LE((ip.primal() - reference).lpNorm<Eigen::Infinity>(), primal_tol) << "trial " << trial;
    // Multipliers are unique here (active rows independent): compare them too.
    EXPECT_LE((ip.row_multipliers() - p.lambda).lpNorm<Eigen::Infinity>(), dual_tol) << "trial " << trial;
    EXPECT_LE((ip.variable_multipliers() - p.z).lpNorm<Eigen::Infinity>(), dual_tol) << "trial " << trial;
  }
}

TEST(InteriorPointQp, DuplicatedActiveRowKeepsPrimalAndTotalMultiplier) {
  std::mt19937 rng(11);
  Planted p = random_qp(rng, 6, 1, 3, false);
  // Duplicate row 1 (active at lower): multipliers are no longer unique, their sum is.
  DenseQp& q = p.qp;
  q.A.conservativeResize(5, Eigen::NoChange);
  q.A.row(4) = q.A.row(1);
  q.r_lo.conservativeResize(5);
  q.r_hi.conservativeResize(5);
  q.r_lo[4] = q.r_lo[1];
  q.r_hi[4] = q.r_hi[1];
  sqp::SparseKkt kkt = sparse_kkt(q);
  sqp::InteriorPointQp ip(6, 5);
  ASSERT_EQ(ip.solve(kkt, q.g, q.d_lo, q.d_hi, q.r_lo, q.r_hi), sqp::QpStatus::solved);
  EXPECT_LE((ip.primal() - p.x).lpNorm<Eigen::Infinity>(), 1e-6);
  EXPECT_NEAR(ip.row_multipliers()[1] + ip.row_multipliers()[4], p.lambda[1], 1e-5);
}

TEST(InteriorPointQp, ReportsInfeasibleInequalities) {
  // 0 <= d <= 1 but d1 + d2 >= 3.
  DenseQp q;
  q.H = MatrixXd::Identity(2, 2);
  q.g = VectorXd::Zero(2);
  q.A = MatrixXd::Ones(1, 2);
  q.r_lo = VectorXd::Constant(1, 3.0);
  q.r_hi = VectorXd::Constant(1, inf);
  q.d_lo = VectorXd::Zero(2);
  q.d_hi = VectorXd::Ones(2);
  sqp::SparseKkt kkt = sparse_kkt(q);
  sqp::InteriorPointQp ip(2, 1);
  EXPECT_EQ(ip.solve(kkt, q.g, q.d_lo, q.d_hi, q.r_lo, q.r_hi), sqp::QpStatus::infeasible);
  EXPECT_LE(ip.iterations(), 100);
}

TEST(InteriorPointQp, ReportsInconsistentEqualities) {
  // d1 + d2 = 1 and d1 + d2 = 2, with a bound so that the slack machinery is active.
  DenseQp q;
  q.H = MatrixXd::Identity(2, 2);
  q.g = VectorXd::Zero(2);
  q.A = MatrixXd::Ones(2, 2);
  q.r_lo = Eigen::Vector2d(1.0, 2.0);
  q.r_hi = q.r_lo;
  q.d_lo = VectorXd::Constant(2, -10.0);
  q.d_hi = VectorXd::Constant(2, inf);
  sqp::SparseKkt kkt = sparse_kkt(q);
  sqp::InteriorPointQp ip(2, 2);
  EXPECT_EQ(ip.solve(kkt, q.g, q.d_lo, q.d_hi, q.r_lo, q.r_hi), sqp::QpStatus::infeasible);
}

// A linear-quadratic OCP with random data: N = 6, 3 states, 2 controls, 1 parameter, 1
// path constraint per stage, stage-dependent sizes at the end (no control at N).
class RandomLqOcp final : public sqp::OcpProblem {
 public:
  explicit RandomLqOcp(unsigned seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> U(-1.0, 1.0);
    for (int k = 0; k <= kN; ++k) {
      const int nw = nw_of(k), nx1 = k < kN ? 3 : 0, ng = k < kN ? 1 : 0;
      const MatrixXd M = MatrixXd::NullaryExpr(nw, nw, [&] { return U(rng); });
      H_.push_back(M.transpose() * M + 0.5 * MatrixXd::Identity(nw, nw));
      F_.push_back(MatrixXd::NullaryExpr(nx1, nw, [&] { return 0.5 * U(rng); }));
      G_.push_back(MatrixXd::NullaryExpr(ng, nw, [&] { return U(rng); }));
    }
  }
  int num_stages() const override { return kN; }
  int num_parameters() const override { return 1; }
  sqp::StageDimensions dimensions(int k) const override { return k < kN ? sqp::StageDimensions{3, 2, 1} : sqp::StageDimensions{3, 0, 0}; }
  void stage_bounds(int, sqp::Vec xl, sqp::Vec xu, sqp::Vec ul, sqp::Vec uu, sqp::Vec gl, sqp::Vec gu) const override {
    xl.setConstant(-inf), xu.setConstant(inf), ul.setConstant(-0.3), uu.setConstant(0.3), gl.setConstant(-0.2), gu.setConstant(0.2);
  }
  void initial_guess(int, sqp::Vec x, sqp::Vec u) const override { x.setZero(), u.setZero(); }
  bool evaluate(int, sqp::ConstVec, sqp::ConstVec, sqp::ConstVec, double&, sqp::Vec, sqp::Vec) override { return true; }
  bool evaluate_derivatives(int, sqp::ConstVec, sqp::ConstVec, sqp::ConstVec, sqp::Vec, sqp::Mat, sqp::Mat) override { return true; }
  bool evaluate_hessian(int, sqp::ConstVec, sqp::ConstVec, sqp::ConstVec, double, sqp::ConstVec, sqp::ConstVec, sqp::Mat) override {
    return true;
  }
  static int nw_of(int k) { return k < kN ? 6 : 4; }
  static constexpr int kN = 6;
  std::vector<MatrixXd> H_, F_, G_;
};

TEST(RiccatiKkt, MatchesSparseBackendOnOcpStructuredQp) {
  for (unsigned seed : {1u, 2u, 3u}) {
    RandomLqOcp ocp(seed);
    const sqp::OcpLayout layout(ocp);
    const int n = layout.num_variables, m = layout.num_constraints;
    // Dense matrices of the QP in the flat layout, then both backends from them.
    MatrixXd H = MatrixXd::Zero(n, n), A = MatrixXd::Zero(m, n);
    sqp::RiccatiKkt riccati(layout);
    for (int k = 0; k <= RandomLqOcp::kN; ++k) {
      const auto& s = layout.stages[k];
      std::vector<int> cols;
      for (int j = 0; j < s.nx + s.nu; ++j) cols.push_back(s.x_offset + j);
      cols.push_back(layout.p_offset);
      for (std::size_t a = 0; a < cols.size(); ++a) {
        for (std::size_t b = 0; b < cols.size(); ++b) H(cols[a], cols[b]) += ocp.H_[k](a, b);
        for (int i = 0; i < s.ng; ++i) A(s.g_offset + i, cols[a]) = ocp.G_[k](i, a);
        for (int i = 0; i < s.nx_next; ++i) A(s.d_offset + i, cols[a]) = -ocp.F_[k](i, a);
      }
      for (int i = 0; i < s.nx_next; ++i) A(s.d_offset + i, layout.stages[k + 1].x_offset + i) = 1.0;
      riccati.stage(k).hessian = ocp.H_[k];
      riccati.stage(k).dynamics_jacobian = ocp.F_[k];
      riccati.stage(k).path_jacobian = ocp.G_[k];
    }
    DenseQp q;
    q.H = H;
    q.A = A;
    std::mt19937 rng(seed + 100);
    std::uniform_real_distribution<double> U(-1.0, 1.0);
    q.g = VectorXd::NullaryExpr(n, [&] { return U(rng); });
    VectorXd x_lo(n), x_hi(n);
    q.r_lo.resize(m);
    q.r_hi.resize(m);
    sqp::ocp_bounds(ocp, layout, x_lo, x_hi, q.r_lo, q.r_hi);
    q.d_lo = x_lo;
    q.d_hi = x_hi;
    for (const auto& s : layout.stages)  // defect right-hand sides: the QP is not homogeneous
      for (int i = 0; i < s.nx_next; ++i) q.r_lo[s.d_offset + i] = q.r_hi[s.d_offset + i] = 0.1 * U(rng);
    sqp::SparseKkt sparse = sparse_kkt(q);
    sqp::InteriorPointQp ip_sparse(n, m), ip_riccati(n, m);
    ASSERT_EQ(ip_sparse.solve(sparse, q.g, q.d_lo, q.d_hi, q.r_lo, q.r_hi), sqp::QpStatus::solved);
    ASSERT_EQ(ip_riccati.solve(riccati, q.g, q.d_lo, q.d_hi, q.r_lo, q.r_hi), sqp::QpStatus::solved);
    EXPECT_LE((ip_sparse.primal() - ip_riccati.primal()).lpNorm<Eigen::Infinity>(), 1e-7);
    EXPECT_LE((ip_sparse.row_multipliers() - ip_riccati.row_multipliers()).lpNorm<Eigen::Infinity>(), 1e-6);
    EXPECT_LE((ip_sparse.variable_multipliers() - ip_riccati.variable_multipliers()).lpNorm<Eigen::Infinity>(), 1e-6);
    // Dense KKT residual of the Riccati solution.
    const VectorXd& d = ip_riccati.primal();
    const VectorXd stationarity = H * d + q.g + A.transpose() * ip_riccati.row_multipliers() + ip_riccati.variable_multipliers();
    EXPECT_LE(stationarity.lpNorm<Eigen::Infinity>(), 1e-7);
    const VectorXd Ad = A * d;
    for (int i = 0; i < m; ++i) {
      EXPECT_GE(Ad[i], q.r_lo[i] - 1e-7);
      EXPECT_LE(Ad[i], q.r_hi[i] + 1e-7);
    }
    // Some control bound or path constraint is active, so the test exercises the barrier terms.
    EXPECT_GT(ip_riccati.variable_multipliers().lpNorm<Eigen::Infinity>() + ip_riccati.row_multipliers().head(1).lpNorm<Eigen::Infinity>(), 1e-3);
  }
}

TEST(RiccatiKkt, ReportsInfeasiblePathConstraint) {
  RandomLqOcp ocp(5);
  const sqp::OcpLayout layout(ocp);
  const int n = layout.num_variables, m = layout.num_constraints;
  sqp::RiccatiKkt riccati(layout);
  for (int k = 0; k <= RandomLqOcp::kN; ++k) {
    riccati.stage(k).hessian = ocp.H_[k];
    riccati.stage(k).dynamics_jacobian = ocp.F_[k];
    riccati.stage(k).path_jacobian.setZero();
    if (k < RandomLqOcp::kN) riccati.stage(k).path_jacobian(0, 3) = 1.0;  // g_k = u_k,0
  }
  VectorXd x_lo(n), x_hi(n), r_lo(m), r_hi(m);
  sqp::ocp_bounds(ocp, layout, x_lo, x_hi, r_lo, r_hi);
  r_lo[layout.stages[2].g_offset] = 1.0;  // u_2,0 >= 1 contradicts |u| <= 0.3
  r_hi[layout.stages[2].g_offset] = inf;
  sqp::InteriorPointQp ip(n, m);
  EXPECT_EQ(ip.solve(riccati, VectorXd::Zero(n), x_lo, x_hi, r_lo, r_hi), sqp::QpStatus::infeasible);
}

}  // namespace

namespace {

// An OCP-structured QP with exact path equalities of every kind the Riccati backend
// eliminates: N = 6, nx = 3, nu = 2, np = 1. Every stage k < N has one path
// inequality and one mixed equality (x, u, p); stage 0 and 2 a state-only equality;
// stage 4 a state equality c'x_4 = . with c orthogonal to the range of B_3, so that it
// cannot be met by u_3 and travels two stages back; stage N a terminal equality on
// (x_N, p). The right-hand sides come from a point inside the bounds, so the QP is
// feasible.
struct EqualityOcpQp {
  static constexpr int kN = 6, kNx = 3, kNu = 2;
  sqp::OcpLayout layout;
  std::vector<MatrixXd> H, F, G;
  std::vector<std::vector<int>> equality;  // per stage: which local rows are equalities
  DenseQp q;

  class Shape final : public sqp::OcpProblem {
   public:
    int num_stages() const override { return kN; }
    int num_parameters() const override { return 1; }
    sqp::StageDimensions dimensions(int k) const override {
      if (k == kN) return {kNx, 0, 1};
      return {kNx, kNu, (k == 0 || k == 2 || k == 4) ? 3 : 2};
    }
    void stage_bounds(int, sqp::Vec xl, sqp::Vec xu, sqp::Vec ul, sqp::Vec uu, sqp::Vec gl, sqp::Vec gu) const override {
      xl.setConstant(-inf), xu.setConstant(inf), ul.setConstant(-0.3), uu.setConstant(0.3);
      gl.setConstant(-0.2), gu.setConstant(0.2);
    }
    void initial_guess(int, sqp::Vec x, sqp::Vec u) const override { x.setZero(), u.setZero(); }
    bool evaluate(int, sqp::ConstVec, sqp::ConstVec, sqp::ConstVec, double&, sqp::Vec, sqp::Vec) override { return true; }
    bool evaluate_derivatives(int, sqp::ConstVec, sqp::ConstVec, sqp::ConstVec, sqp::Vec, sqp::Mat, sqp::Mat) override { return true; }
    bool evaluate_hessian(int, sqp::ConstVec, sqp::ConstVec, sqp::ConstVec, double, sqp::ConstVec, sqp::ConstVec, sqp::Mat) override {
      return true;
    }
  };

  VectorXd interior;  // the feasible point the equality right-hand sides come from

  // exact_rows = false: the same rows, all of them inequalities (|g| <= 0.2).
  explicit EqualityOcpQp(unsigned seed, double hessian_shift = 0.5, bool exact_rows = true) {
    Shape shape;
    layout = sqp::OcpLayout(shape);
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> U(-1.0, 1.0);
    auto rnd = [&](int r, int c) { return MatrixXd(MatrixXd::NullaryExpr(r, c, [&] { return U(rng); })); };
    for (int k = 0; k <= kN; ++k) {
      const auto& s = layout.stages[k];
      const int nw = s.nx + s.nu + 1;
      const MatrixXd M = rnd(nw, nw);
      H.push_back(M.transpose() * M + hessian_shift * MatrixXd::Identity(nw, nw));
      F.push_back(0.5 * rnd(s.nx_next, nw));
      MatrixXd g = rnd(s.ng, nw);
      std::vector<int> eq;
      if (k < kN) eq.push_back(1);                         // mixed
      if (k == 0 || k == 2) g.row(2).segment(kNx, kNu + 1).setZero(), eq.push_back(2);  // state only
      if (k == kN) eq.push_back(0);  // (x_N, p)
      G.push_back(g);
      equality.push_back(eq);
    }
    // Stage 4's state row c' x_4 with c' B_3 = 0: the control u_3 cannot meet it.
    const MatrixXd B3 = F[3].middleCols(kNx, kNu);
    const Eigen::Vector3d b0 = B3.col(0), b1 = B3.col(1), c = b0.cross(b1).normalized();
    G[4].row(2).setZero();
    G[4].row(2).head(kNx) = c.transpose();
    equality[4].push_back(2);

    const int n = layout.num_variables, m = layout.num_constraints;
    q.H = MatrixXd::Zero(n, n);
    q.A = MatrixXd::Zero(m, n);
    for (int k = 0; k <= kN; ++k) {
      const auto& s = layout.stages[k];
      std::vector<int> cols;
      for (int j = 0; j < s.nx + s.nu; ++j) cols.push_back(s.x_offset + j);
      cols.push_back(layout.p_offset);
      for (std::size_t a = 0; a < cols.size(); ++a) {
        for (std::size_t b = 0; b < cols.size(); ++b) q.H(cols[a], cols[b]) += H[k](a, b);
        for (int i = 0; i < s.ng; ++i) q.A(s.g_offset + i, cols[a]) = G[k](i, a);
        for (int i = 0; i < s.nx_next; ++i) q.A(s.d_offset + i, cols[a]) = -F[k](i, a);
      }
      for (int i = 0; i < s.nx_next; ++i) q.A(s.d_offset + i, layout.stages[k + 1].x_offset + i) = 1.0;
    }
    q.g = rnd(n, 1);
    q.d_lo.resize(n), q.d_hi.resize(n), q.r_lo.resize(m), q.r_hi.resize(m);
    sqp::ocp_bounds(shape, layout, q.d_lo, q.d_hi, q.r_lo, q.r_hi);
    // A point well inside the bounds and inequality rows fixes the equality right-hand sides.
    interior = 0.02 * rnd(n, 1);
    if (!exact_rows)
      for (auto& eq : equality) eq.clear();
    const VectorXd a = q.A * interior;
    for (int k = 0; k <= kN; ++k) {
      const auto& s = layout.stages[k];
      for (int i = 0; i < s.nx_next; ++i) q.r_lo[s.d_offset + i] = q.r_hi[s.d_offset + i] = a[s.d_offset + i];
      for (int i : equality[k]) q.r_lo[s.g_offset + i] = q.r_hi[s.g_offset + i] = a[s.g_offset + i];
    }
  }

  std::vector<char> equality_mask() const {
    std::vector<char> mask(layout.num_constraints, 0);
    for (int i = 0; i < layout.num_constraints; ++i) mask[i] = q.r_lo[i] == q.r_hi[i];
    return mask;
  }
  void fill(sqp::RiccatiKkt& kkt) const {
    for (int k = 0; k <= kN; ++k) {
      kkt.stage(k).hessian = H[k];
      kkt.stage(k).dynamics_jacobian = F[k];
      kkt.stage(k).path_jacobian = G[k];
    }
  }
};

TEST(RiccatiKkt, ExactPathEqualitiesMatchSparseBackend) {
  for (unsigned seed = 11; seed < 19; ++seed) {
    const EqualityOcpQp e(seed);
    const DenseQp& q = e.q;
    const int n = e.layout.num_variables, m = e.layout.num_constraints;
    sqp::RiccatiKkt riccati(e.layout, e.equality_mask());
    e.fill(riccati);
    for (int i = 0; i < m; ++i) ASSERT_EQ(riccati.row_is_equality(i), q.r_lo[i] == q.r_hi[i]) << i;
    sqp::SparseKkt sparse = sparse_kkt(q);
    // One Newton system with random barrier weights on the inequality rows and bounds,
    // solved by both backends: the same step and multipliers to rounding.
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> U(0.0, 1.0);
    VectorXd sigma_d = VectorXd::NullaryExpr(n, [&] { return U(rng); });
    VectorXd sigma_r = VectorXd::Zero(m);
    for (int i = 0; i < m; ++i)
      if (!riccati.row_is_equality(i)) sigma_r[i] = 10.0 * U(rng);
    const VectorXd r_d = VectorXd::NullaryExpr(n, [&] { return U(rng) - 0.5; });
    const VectorXd r_rows = VectorXd::NullaryExpr(m, [&] { return U(rng) - 0.5; });
    VectorXd dd_s(n), dy_s(m), dd_r(n), dy_r(m), dz(n);
    const VectorXd no_fixed = VectorXd::Zero(n);
    ASSERT_TRUE(sparse.factor(sigma_d, sigma_r));
    ASSERT_TRUE(riccati.factor(sigma_d, sigma_r));
    sparse.solve(r_d, r_rows, no_fixed, dd_s, dy_s, dz);
    riccati.solve(r_d, r_rows, no_fixed, dd_r, dy_r, dz);
    // Both are direct solves, with refinement, of systems with condition 6e3..2e5 and
    // multipliers up to ~2e3: agreement to 1e-9 relative to the solution's size.
    EXPECT_LE((dd_s - dd_r).lpNorm<Eigen::Infinity>(), 1e-9 * (1.0 + dd_s.lpNorm<Eigen::Infinity>())) << seed;
    EXPECT_LE((dy_s - dy_r).lpNorm<Eigen::Infinity>(), 1e-9 * (1.0 + dy_s.lpNorm<Eigen::Infinity>())) << seed;
    // The Riccati step against the dense Newton system itself.
    MatrixXd K = q.H;
    K.diagonal() += sigma_d;
    VectorXd res_d = -r_d, res_e = VectorXd::Zero(m);
    for (int i = 0; i < m; ++i) {
      if (riccati.row_is_equality(i)) {
        res_e[i] = q.A.row(i).dot(dd_r) - r_rows[i];
      } else {
        K += sigma_r[i] * q.A.row(i).transpose() * q.A.row(i);
        EXPECT_EQ(dy_r[i], 0.0);
      }
    }
    res_d += K * dd_r + q.A.transpose() * dy_r;
    // Backward error: rounding (1e-16) times |K| |d| + |A| |dy| ~ 1e2..1e4.
    EXPECT_LE(res_d.lpNorm<Eigen::Infinity>(), 1e-11 * (1.0 + dy_r.lpNorm<Eigen::Infinity>())) << seed;
    EXPECT_LE(res_e.lpNorm<Eigen::Infinity>(), 1e-11) << seed;

    // The whole interior-point QP on both backends.
    sqp::InteriorPointQp ip_sparse(n, m), ip_riccati(n, m);
    sqp::QpOptions o;
    o.tolerance = 1e-11;
    ASSERT_EQ(ip_sparse.solve(sparse, q.g, q.d_lo, q.d_hi, q.r_lo, q.r_hi, o), sqp::QpStatus::solved) << seed;
    ASSERT_EQ(ip_riccati.solve(riccati, q.g, q.d_lo, q.d_hi, q.r_lo, q.r_hi, o), sqp::QpStatus::solved) << seed;
    // Both QPs solved to 1e-11 (scaled residuals); multipliers are up to ~2e3 in size.
    EXPECT_LE((ip_sparse.primal() - ip_riccati.primal()).lpNorm<Eigen::Infinity>(), 1e-9) << seed;
    EXPECT_LE((ip_sparse.row_multipliers() - ip_riccati.row_multipliers()).lpNorm<Eigen::Infinity>(), 1e-8) << seed;
    const VectorXd Ad = q.A * ip_riccati.primal();
    for (int i = 0; i < m; ++i) {
      if (riccati.row_is_equality(i)) {
        EXPECT_NEAR(Ad[i], q.r_lo[i], 1e-11) << seed << " row " << i;  // exact, not relaxed by 1e-8
      }
    }
  }
}

TEST(RiccatiKkt, ConvexityTestOnTheNullSpaceOfPathEqualities) {
  // Indefinite stage Hessians: the reduced Hessian on the null space of all equality
  // rows decides, as the dense eigenvalue computation does; the sparse inertia test agrees.
  int convex = 0, not_convex = 0;
  for (unsigned seed = 30; seed < 40; ++seed) {
    for (double shift : {-2.0, -1.0, -0.5, -0.2, 0.0, 0.3}) {
      const EqualityOcpQp e(seed, shift);
      const DenseQp& q = e.q;
      const int n = e.layout.num_variables;
      std::vector<int> eq_rows;
      for (int i = 0; i < e.layout.num_constraints; ++i)
        if (q.r_lo[i] == q.r_hi[i]) eq_rows.push_back(i);
      MatrixXd AE(eq_rows.size(), n);
      for (std::size_t i = 0; i < eq_rows.size(); ++i) AE.row(static_cast<Eigen::Index>(i)) = q.A.row(eq_rows[i]);
      Eigen::FullPivLU<MatrixXd> lu(AE);
      const MatrixXd Z = lu.kernel();
      // Z'HZ positive definite for any basis Z of the null space (Sylvester's law).
      const VectorXd eig = Eigen::SelfAdjointEigenSolver<MatrixXd>(Z.transpose() * q.H * Z).eigenvalues();
      const double lowest = eig.minCoeff(), margin = eig.cwiseAbs().minCoeff();
      if (margin < 1e-3) continue;  // too close to singular to call
      sqp::RiccatiKkt riccati(e.layout, e.equality_mask());
      e.fill(riccati);
      sqp::SparseKkt sparse = sparse_kkt(q);
      const VectorXd none = VectorXd::Zero(n), no_rows = VectorXd::Zero(e.layout.num_constraints);
      const bool expected = lowest > 0.0;
      EXPECT_EQ(riccati.is_convex(none, no_rows), expected) << seed << " shift " << shift;
      EXPECT_EQ(sparse.is_convex(none, no_rows), expected) << seed << " shift " << shift;
      (expected ? convex : not_convex)++;
    }
  }
  EXPECT_GT(convex, 3);
  EXPECT_GT(not_convex, 3);
}


// Fixed variables (d_lo == d_hi) on an EqualityOcpQp: the Riccati backend keeps them as
// exact rows of its stage elimination; the reference is the sparse backend given them
// as explicit equality rows e_i' d = c (their multipliers are the bound multipliers).
struct FixedOcpQp {
  DenseQp riccati_qp, reference;
  std::vector<int> fixed;  // flat variable indices
  std::vector<char> fixed_mask;

  FixedOcpQp(const EqualityOcpQp& e, const std::vector<std::pair<int, int>>& stage_and_local) {
    const sqp::OcpLayout& layout = e.layout;
    const int n = layout.num_variables, m = layout.num_constraints;
    fixed_mask.assign(n, 0);
    for (auto [k, j] : stage_and_local) {
      const auto& s = layout.stages[k];
      const int i = j < s.nx + s.nu ? s.x_offset + j : layout.p_offset + (j - s.nx - s.nu);
      fixed.push_back(i);
      fixed_mask[i] = 1;
    }
    riccati_qp = e.q;
    for (int i : fixed) riccati_qp.d_lo[i] = riccati_qp.d_hi[i] = e.interior[i];
    reference = e.q;
    const int nf = static_cast<int>(fixed.size());
    reference.A.conservativeResize(m + nf, n);
    reference.r_lo.conservativeResize(m + nf);
    reference.r_hi.conservativeResize(m + nf);
    for (int j = 0; j < nf; ++j) {
      reference.A.row(m + j).setZero();
      reference.A(m + j, fixed[j]) = 1.0;
      reference.r_lo[m + j] = reference.r_hi[m + j] = e.interior[fixed[j]];
      reference.d_lo[fixed[j]] = -inf;
      reference.d_hi[fixed[j]] = inf;
    }
  }
};

TEST(RiccatiKkt, FixedVariablesAreExactRowsOnBothBackends) {
  // Fixed states at stage 0 (all of x_0 and the parameter: the start at rest and a
  // fixed duration, so z_0 is determined; or one state next to a state-only equality),
  // fixed controls in the middle, a fixed state at stage 3 that travels back to stage 2,
  // fixed terminal states.
  const std::vector<std::pair<int, int>> with_rows = {{0, 1}, {3, 2}, {5, 4}, {6, 0}};
  const std::vector<std::pair<int, int>> without_rows = {{0, 0}, {0, 1}, {0, 2}, {0, 5}, {2, 4}, {4, 0}, {4, 3}, {6, 2}};
  int cases = 0;
  for (bool exact_rows : {true, false}) {
    for (unsigned seed = 51; seed < 57; ++seed) {
      const EqualityOcpQp e(seed, 0.5, exact_rows);
      const FixedOcpQp f(e, exact_rows ? with_rows : without_rows);
      const int n = e.layout.num_variables, m = e.layout.num_constraints, nf = static_cast<int>(f.fixed.size());
      std::vector<char> eq_mask(m, 0);
      for (int i = 0; i < m; ++i) eq_mask[i] = f.riccati_qp.r_lo[i] == f.riccati_qp.r_hi[i];
      sqp::RiccatiKkt riccati(e.layout, eq_mask, f.fixed_mask);
      e.fill(riccati);
      for (int i = 0; i < n; ++i) ASSERT_EQ(riccati.variable_is_fixed(i), f.fixed_mask[i] != 0);
      sqp::SparseKkt sparse = sparse_kkt(f.reference);

      // One Newton system: random barrier weights (none on the fixed variables, as the
      // IP keeps no slacks for them), random right-hand sides including the fixed steps.
      std::mt19937 rng(seed);
      std::uniform_real_distribution<double> U(0.0, 1.0);
      VectorXd sigma_d = VectorXd::NullaryExpr(n, [&] { return U(rng); });
      for (int i : f.fixed) sigma_d[i] = 0.0;
      VectorXd sigma_r = VectorXd::Zero(m + nf);
      for (int i = 0; i < m; ++i)
        if (!riccati.row_is_equality(i)) sigma_r[i] = 10.0 * U(rng);
      const VectorXd r_d = VectorXd::NullaryExpr(n, [&] { return U(rng) - 0.5; });
      VectorXd r_rows = VectorXd::NullaryExpr(m + nf, [&] { return U(rng) - 0.5; });
      VectorXd r_fixed = VectorXd::Zero(n);
      for (int j = 0; j < nf; ++j) r_fixed[f.fixed[j]] = r_rows[m + j];
      VectorXd dd_s(n), dy_s(m + nf), dz_s(n), dd_r(n), dy_r(m), dz_r(n);
      ASSERT_TRUE(sparse.factor(sigma_d, sigma_r)) << seed;
      ASSERT_TRUE(riccati.factor(sigma_d, sigma_r.head(m))) << seed;
      sparse.solve(r_d, r_rows, VectorXd::Zero(n), dd_s, dy_s, dz_s);
      riccati.solve(r_d, r_rows.head(m), r_fixed, dd_r, dy_r, dz_r);
      VectorXd dz_ref = VectorXd::Zero(n);
      for (int j = 0; j < nf; ++j) dz_ref[f.fixed[j]] = dy_s[m + j];
      // As in ExactPathEqualitiesMatchSparseBackend: two direct solves with refinement
      // of systems with condition ~1e3..1e5 agree to 1e-9 of the solution's size.
      const double scale = 1.0 + dy_s.lpNorm<Eigen::Infinity>();
      EXPECT_LE((dd_s - dd_r).lpNorm<Eigen::Infinity>(), 1e-9 * (1.0 + dd_s.lpNorm<Eigen::Infinity>())) << seed;
      EXPECT_LE((dy_s.head(m) - dy_r).lpNorm<Eigen::Infinity>(), 1e-9 * scale) << seed;
      EXPECT_LE((dz_ref - dz_r).lpNorm<Eigen::Infinity>(), 1e-9 * scale) << seed;
      for (int i = 0; i < n; ++i) {
        if (!f.fixed_mask[i]) {
          EXPECT_EQ(dz_r[i], 0.0);
        }
      }
      for (int j = 0; j < nf; ++j) EXPECT_NEAR(dd_r[f.fixed[j]], r_fixed[f.fixed[j]], 1e-12) << seed;

      // The whole interior-point QP: Riccati with d_lo == d_hi against the reference.
      sqp::InteriorPointQp ip_sparse(n, m + nf), ip_riccati(n, m);
      sqp::QpOptions o;
      o.tolerance = 1e-11;
      const DenseQp& rq = f.riccati_qp;
      const DenseQp& sq = f.reference;
      ASSERT_EQ(ip_sparse.solve(sparse, sq.g, sq.d_lo, sq.d_hi, sq.r_lo, sq.r_hi, o), sqp::QpStatus::solved) << seed;
      ASSERT_EQ(ip_riccati.solve(riccati, rq.g, rq.d_lo, rq.d_hi, rq.r_lo, rq.r_hi, o), sqp::QpStatus::solved) << seed;
      VectorXd z_ref = ip_sparse.variable_multipliers();
      for (int j = 0; j < nf; ++j) z_ref[f.fixed[j]] = ip_sparse.row_multipliers()[m + j];
      // Both solved to 1e-11 (scaled residuals); multipliers of size up to ~1e3.
      EXPECT_LE((ip_sparse.primal() - ip_riccati.primal()).lpNorm<Eigen::Infinity>(), 1e-9) << seed;
      EXPECT_LE((ip_sparse.row_multipliers().head(m) - ip_riccati.row_multipliers()).lpNorm<Eigen::Infinity>(), 1e-8) << seed;
      EXPECT_LE((z_ref - ip_riccati.variable_multipliers()).lpNorm<Eigen::Infinity>(), 1e-8) << seed;
      // Fixed exactly (not to the 1e-8 relaxation a slack pair would allow).
      for (int i : f.fixed) EXPECT_NEAR(ip_riccati.primal()[i], rq.d_lo[i], 1e-12) << seed << " variable " << i;
      // Full KKT of the Riccati QP solution in the flat dense form.
      const VectorXd& d = ip_riccati.primal();
      const VectorXd stationarity = rq.H * d + rq.g + rq.A.transpose() * ip_riccati.row_multipliers() + ip_riccati.variable_multipliers();
      EXPECT_LE(stationarity.lpNorm<Eigen::Infinity>(), 1e-9 * (1.0 + ip_riccati.variable_multipliers().lpNorm<Eigen::Infinity>())) << seed;
      // The fixed multipliers are not all zero: the rows bind.
      EXPECT_GT(z_ref(f.fixed).lpNorm<Eigen::Infinity>(), 1e-3) << seed;

      // The sparse backend keeps fixed variables exact as well (GeneralModel builds it so).
      sqp::SparseKkt sparse_fixed = sparse_kkt(rq, f.fixed_mask);
      for (int i = 0; i < n; ++i) ASSERT_EQ(sparse_fixed.variable_is_fixed(i), f.fixed_mask[i] != 0);
      sqp::InteriorPointQp ip_sparse_fixed(n, m);
      ASSERT_EQ(ip_sparse_fixed.solve(sparse_fixed, rq.g, rq.d_lo, rq.d_hi, rq.r_lo, rq.r_hi, o), sqp::QpStatus::solved) << seed;
      EXPECT_LE((ip_sparse.primal() - ip_sparse_fixed.primal()).lpNorm<Eigen::Infinity>(), 1e-9) << seed;
      EXPECT_LE((z_ref - ip_sparse_fixed.variable_multipliers()).lpNorm<Eigen::Infinity>(), 1e-8) << seed;
      for (int i : f.fixed) EXPECT_NEAR(ip_sparse_fixed.primal()[i], rq.d_lo[i], 1e-12) << seed << " variable " << i;
      ++cases;
    }
  }
  EXPECT_EQ(cases, 12);
}

}  // namespace
