// RiccatiKkt's fixed-size stage kernels (the instances for the bench's stage shapes,
// kStageShapes in riccati_kkt.cpp) against its run-time-size instance: the same random
// OCP-structured QP through both gives the same bits in every operation the IP QP uses
// (factorisation, Newton solve, products with the Hessian and Jacobian, convexity
// test) and in the whole interior-point solve. The kernels promise identical loops in
// identical order, so any difference, even in the last bit, is a bug: the take-off's
// path through the SQP turns last-bit differences into other iterates.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cstring>
#include <random>

#include "springbok/solver/ocp.hpp"
#include "springbok/solver/qp.hpp"

namespace sqp = springbok::solver;
using Eigen::MatrixXd;
using Eigen::VectorXd;

namespace {

constexpr double inf = sqp::kInfinity;

bool same_bits(const VectorXd& a, const VectorXd& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), sizeof(double) * static_cast<std::size_t>(a.size())) == 0;
}

// N + 1 stages of (nx, nu) with np parameters, two path rows per stage k < N (one
// inequality, one that may be made an equality) and one at stage N.
class ShapeOcp final : public sqp::OcpProblem {
 public:
  ShapeOcp(int nx, int nu, int np) : nx_(nx), nu_(nu), np_(np) {}
  static constexpr int kN = 5;
  int num_stages() const override { return kN; }
  int num_parameters() const override { return np_; }
  sqp::StageDimensions dimensions(int k) const override { return {nx_, k < kN ? nu_ : 0, k < kN ? 2 : 1}; }
  void stage_bounds(int, sqp::Vec xl, sqp::Vec xu, sqp::Vec ul, sqp::Vec uu, sqp::Vec gl, sqp::Vec gu) const override {
    // Without controls the states carry the bounds, so the barrier terms enter Q.
    xl.setConstant(nu_ > 0 ? -inf : -0.5), xu.setConstant(nu_ > 0 ? inf : 0.5);
    ul.setConstant(-0.3), uu.setConstant(0.3), gl.setConstant(-0.2), gu.setConstant(0.2);
  }
  void parameter_bounds(sqp::Vec lo, sqp::Vec hi) const override { lo.setConstant(-1.0), hi.setConstant(1.0); }
  void initial_guess(int, sqp::Vec x, sqp::Vec u) const override { x.setZero(), u.setZero(); }
  bool evaluate(int, sqp::ConstVec, sqp::ConstVec, sqp::ConstVec, double&, sqp::Vec, sqp::Vec) override { return true; }
  bool evaluate_derivatives(int, sqp::ConstVec, sqp::ConstVec, sqp::ConstVec, sqp::Vec, sqp::Mat, sqp::Mat) override { return true; }
  bool evaluate_hessian(int, sqp::ConstVec, sqp::ConstVec, sqp::ConstVec, double, sqp::ConstVec, sqp::ConstVec, sqp::Mat) override {
    return true;
  }

 private:
  int nx_, nu_, np_;
};

struct Case {
  int nx, nu, np;
};

TEST(RiccatiKkt, FixedSizeStageKernelsEqualTheRunTimeSizeInstanceBitForBit) {
  // The (nz = nx + np, nu, nz_{k+1}, np) shapes of kStageShapes: double integrator and
  // pendulum (2, 1, 2, 0), minimum time (3, 1, 3, 1), landing (12, 0, 12, 6), take-off
  // (13, 5, 13, 2).
  const Case cases[] = {{2, 1, 0}, {2, 1, 1}, {6, 0, 6}, {11, 5, 2}};
  for (const Case& c : cases) {
    for (bool exact : {false, true}) {
      const ShapeOcp ocp(c.nx, c.nu, c.np);
      const sqp::OcpLayout layout(ocp);
      const int n = layout.num_variables, m = layout.num_constraints, N = ShapeOcp::kN;
      std::mt19937 rng(1000 * c.nx + 10 * c.nu + c.np + (exact ? 7 : 0));
      std::uniform_real_distribution<double> U(-1.0, 1.0);
      auto rnd = [&](int r, int cols) { return MatrixXd(MatrixXd::NullaryExpr(r, cols, [&] { return U(rng); })); };
      VectorXd d_lo(n), d_hi(n), r_lo(m), r_hi(m);
      sqp::ocp_bounds(ocp, layout, d_lo, d_hi, r_lo, r_hi);
      // Exact rows and fixed variables exercise the stage elimination: a mixed path
      // equality per stage (a state-only one at stage 2 without controls), x_0 fixed (the
      // start at rest of the take-off and the landing) and a fixed control.
      std::vector<char> equality(m, 0), fixed(n, 0);
      if (exact) {
        for (int k = 0; k < N; ++k)
          if (c.nu > 0 || k == 2) equality[layout.stages[k].g_offset + 1] = 1;
        for (int j = 0; j < c.nx; ++j) fixed[layout.stages[0].x_offset + j] = 1;
        if (c.nu > 0) fixed[layout.stages[1].x_offset + c.nx] = 1;
      }
      // Random stage data: Hessians positive definite, defects and path rows dense.
      std::vector<MatrixXd> H, F, G;
      for (int k = 0; k <= N; ++k) {
        const auto& s = layout.stages[k];
        const int nw = s.nx + s.nu + c.np;
        const MatrixXd M = rnd(nw, nw);
        H.push_back(M.transpose() * M + 0.5 * MatrixXd::Identity(nw, nw));
        F.push_back(0.5 * rnd(s.nx_next, nw));
        MatrixXd g = rnd(s.ng, nw);
        if (c.nu == 0 && k == 2) g.row(1).tail(c.np).setZero();  // state only
        G.push_back(g);
      }
      // The right-hand sides of the exact rows (defects, equalities, fixed values) from a
      // point inside the bounds: the QP is feasible.
      const VectorXd interior = 0.02 * rnd(n, 1);
      MatrixXd A = MatrixXd::Zero(m, n);
      for (int k = 0; k <= N; ++k) {
        const auto& s = layout.stages[k];
        std::vector<int> cols;
        for (int j = 0; j < s.nx + s.nu; ++j) cols.push_back(s.x_offset + j);
        for (int j = 0; j < c.np; ++j) cols.push_back(layout.p_offset + j);
        for (std::size_t a = 0; a < cols.size(); ++a) {
          for (int i = 0; i < s.ng; ++i) A(s.g_offset + i, cols[a]) = G[k](i, a);
          for (int i = 0; i < s.nx_next; ++i) A(s.d_offset + i, cols[a]) = -F[k](i, a);
        }
        for (int i = 0; i < s.nx_next; ++i) A(s.d_offset + i, layout.stages[k + 1].x_offset + i) = 1.0;
      }
      const VectorXd a_interior = A * interior;
      for (int i = 0; i < m; ++i)
        if (equality[i]) r_lo[i] = r_hi[i] = a_interior[i];
      for (const auto& s : layout.stages)
        for (int i = 0; i < s.nx_next; ++i) r_lo[s.d_offset + i] = r_hi[s.d_offset + i] = a_interior[s.d_offset + i];
      for (int i = 0; i < n; ++i)
        if (fixed[i]) d_lo[i] = d_hi[i] = interior[i];

      sqp::RiccatiKkt fixed_size(layout, equality, fixed), run_time(layout, equality, fixed);
      run_time.use_run_time_size_kernels(true);
      for (sqp::RiccatiKkt* kkt : {&fixed_size, &run_time})
        for (int k = 0; k <= N; ++k) {
          kkt->stage(k).hessian = H[k];
          kkt->stage(k).dynamics_jacobian = F[k];
          kkt->stage(k).path_jacobian = G[k];
        }
      // Stages 0..N-1 have the case's shape (stage N has no successor: run-time sizes).
      ASSERT_EQ(fixed_size.stages_on_fixed_size_kernels(), N) << c.nx << " " << c.nu << " " << c.np;
      ASSERT_EQ(run_time.stages_on_fixed_size_kernels(), 0);
      const std::string label = std::to_string(c.nx) + "/" + std::to_string(c.nu) + "/" + std::to_string(c.np) + (exact ? " exact" : "");

      // Products with the stage blocks.
      const VectorXd d = rnd(n, 1), v = rnd(m, 1);
      VectorXd out_f(n), out_r(n), rows_f(m), rows_r(m);
      fixed_size.hessian_times(d, out_f);
      run_time.hessian_times(d, out_r);
      EXPECT_TRUE(same_bits(out_f, out_r)) << label;
      fixed_size.jacobian_times(d, rows_f);
      run_time.jacobian_times(d, rows_r);
      EXPECT_TRUE(same_bits(rows_f, rows_r)) << label;
      fixed_size.jacobian_transpose_times(v, out_f);
      run_time.jacobian_transpose_times(v, out_r);
      EXPECT_TRUE(same_bits(out_f, out_r)) << label;

      // One Newton system with random barrier weights (none on fixed variables and exact rows).
      VectorXd sigma_d = 0.5 * (rnd(n, 1).array() + 1.0).matrix(), sigma_r = 5.0 * (rnd(m, 1).array() + 1.0).matrix();
      for (int i = 0; i < n; ++i)
        if (fixed[i]) sigma_d[i] = 0.0;
      for (int i = 0; i < m; ++i)
        if (fixed_size.row_is_equality(i)) sigma_r[i] = 0.0;
      for (double delta : {0.0, 1e-3}) {
        fixed_size.set_regularisation(delta);
        run_time.set_regularisation(delta);
        ASSERT_TRUE(fixed_size.factor(sigma_d, sigma_r)) << label;
        ASSERT_TRUE(run_time.factor(sigma_d, sigma_r)) << label;
        const VectorXd r_d = rnd(n, 1), r_rows = rnd(m, 1);
        VectorXd r_fixed = VectorXd::Zero(n);
        for (int i = 0; i < n; ++i)
          if (fixed[i]) r_fixed[i] = U(rng);
        VectorXd dd_f(n), dy_f(m), dz_f(n), dd_r(n), dy_r(m), dz_r(n);
        fixed_size.solve(r_d, r_rows, r_fixed, dd_f, dy_f, dz_f);
        run_time.solve(r_d, r_rows, r_fixed, dd_r, dy_r, dz_r);
        EXPECT_TRUE(same_bits(dd_f, dd_r)) << label << " delta " << delta;
        EXPECT_TRUE(same_bits(dy_f, dy_r)) << label << " delta " << delta;
        EXPECT_TRUE(same_bits(dz_f, dz_r)) << label << " delta " << delta;
        EXPECT_GT(dd_f.lpNorm<Eigen::Infinity>(), 0.0);  // a real solve, not two zero vectors
      }
      fixed_size.set_regularisation(0.0);
      run_time.set_regularisation(0.0);

      // The convexity test: positive definite as built, not after a negative shift.
      const VectorXd no_w = VectorXd::Zero(n), no_w_rows = VectorXd::Zero(m);
      EXPECT_TRUE(fixed_size.is_convex(no_w, no_w_rows)) << label;
      EXPECT_TRUE(run_time.is_convex(no_w, no_w_rows)) << label;

      // The whole interior-point QP: the same iterations and the same bits.
      const VectorXd g = rnd(n, 1);
      sqp::InteriorPointQp ip_f(n, m), ip_r(n, m);
      const sqp::QpStatus status_f = ip_f.solve(fixed_size, g, d_lo, d_hi, r_lo, r_hi);
      const sqp::QpStatus status_r = ip_r.solve(run_time, g, d_lo, d_hi, r_lo, r_hi);
      ASSERT_EQ(status_f, sqp::QpStatus::solved) << label;
      EXPECT_EQ(status_r, status_f) << label;
      EXPECT_EQ(ip_r.iterations(), ip_f.iterations()) << label;
      EXPECT_TRUE(same_bits(ip_f.primal(), ip_r.primal())) << label;
      EXPECT_TRUE(same_bits(ip_f.row_multipliers(), ip_r.row_multipliers())) << label;
      EXPECT_TRUE(same_bits(ip_f.variable_multipliers(), ip_r.variable_multipliers())) << label;
    }
  }
}

}  // namespace
