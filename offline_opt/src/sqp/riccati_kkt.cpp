#include "springbok/offline_opt/sqp/qp.hpp"

namespace springbok::offline_opt::sqp {

namespace {
constexpr double kFixedPenalty = 1e5;      // removes fixed variables from the convexity test
constexpr double kConvexityMargin = 1e-8;  // curvature below this counts as singular
}

RiccatiKkt::RiccatiKkt(OcpLayout layout) : layout_(std::move(layout)) {
  const int np = layout_.num_parameters;
  const auto stages = layout_.stages.size();
  data_.resize(stages);
  work_.resize(stages);
  equality_.assign(layout_.num_constraints, 0);
  int max_nw = 0;
  for (std::size_t k = 0; k < stages; ++k) {
    const auto& s = layout_.stages[k];
    const int nw = s.nx + s.nu + np, nz = s.nx + np, nz1 = s.nx_next + np, nu = s.nu;
    max_nw = std::max(max_nw, nw);
    data_[k].hessian.setZero(nw, nw);
    data_[k].dynamics_jacobian.setZero(s.nx_next, nw);
    data_[k].path_jacobian.setZero(s.ng, nw);
    Work& w = work_[k];
    w.Q.setZero(nz, nz);
    w.S.setZero(nu, nz);
    w.R.setZero(nu, nu);
    w.P.setZero(nz, nz);
    w.M.setZero(nu, nz);
    // Factorising an identity sizes the LLT's storage (and sets its status) at set-up.
    w.chol_R.compute(Eigen::MatrixXd::Identity(nu, nu));
    const bool has_next = k + 1 < stages;
    w.A.setZero(has_next ? nz1 : 0, nz);
    w.B.setZero(has_next ? nz1 : 0, nu);
    if (has_next) w.A.bottomRightCorner(np, np).setIdentity();  // p_{k+1} = p_k
    w.PA.setZero(w.A.rows(), nz);
    w.PB.setZero(w.A.rows(), nu);
    w.gz.setZero(nz);
    w.gu.setZero(nu);
    w.q.setZero(nz);
    w.r.setZero(nu);
    w.s.setZero(nz);
    w.t.setZero(nu);
    w.b.setZero(w.A.rows());
    w.h.setZero(w.A.rows());
    w.z.setZero(nz);
    w.u.setZero(nu);
    for (int i = 0; i < s.nx_next; ++i) equality_[s.d_offset + i] = 1;
  }
  const int nz0 = layout_.stages.front().nx + np;
  chol_P0_.compute(Eigen::MatrixXd::Identity(nz0, nz0));
  w_.setZero(max_nw);
  hw_.setZero(max_nw);
  check_variables_.setZero(layout_.num_variables);
  zero_rows_.setZero(layout_.num_constraints);
}

// Stage matrices are small (nz, nu ~ 1..20): products use lazyProduct, coefficient-based
// evaluation without the blocked GEMM/GEMV dispatch that dominates at these sizes.
bool RiccatiKkt::factor(ConstVec sigma_variables, ConstVec sigma_rows) {
  const int np = layout_.num_parameters;
  for (int k = static_cast<int>(layout_.stages.size()) - 1; k >= 0; --k) {
    const auto& s = layout_.stages[k];
    const StageData& d = data_[k];
    Work& w = work_[k];
    const int nx = s.nx, nu = s.nu, pw = nx + nu;  // p's first column in w
    // Stage Hessian reordered from w = (x, u, p) to z = (x, p) and u.
    const auto& H = d.hessian;
    w.Q.topLeftCorner(nx, nx) = H.topLeftCorner(nx, nx);
    w.Q.topRightCorner(nx, np) = H.block(0, pw, nx, np);
    w.Q.bottomLeftCorner(np, nx) = H.block(pw, 0, np, nx);
    w.Q.bottomRightCorner(np, np) = H.block(pw, pw, np, np);
    w.S.leftCols(nx) = H.block(nx, 0, nu, nx);
    w.S.rightCols(np) = H.block(nx, pw, nu, np);
    w.R = H.block(nx, nx, nu, nu);
    w.Q.diagonal().head(nx).array() += delta_ + sigma_variables.segment(s.x_offset, nx).array();
    w.R.diagonal().array() += delta_ + sigma_variables.segment(s.x_offset + nx, nu).array();
    if (k == 0) w.Q.diagonal().tail(np).array() += delta_ + sigma_variables.tail(np).array();
    // Barrier terms of the path constraints: C' Sigma C, row by row.
    for (int i = 0; i < s.ng; ++i) {
      const double sigma = sigma_rows[s.g_offset + i];
      if (sigma == 0.0) continue;
      w.gz.head(nx) = d.path_jacobian.row(i).head(nx).transpose();
      w.gz.tail(np) = d.path_jacobian.row(i).tail(np).transpose();
      w.gu = d.path_jacobian.row(i).segment(nx, nu).transpose();
      w.Q.noalias() += sigma * w.gz * w.gz.transpose();
      w.S.noalias() += sigma * w.gu * w.gz.transpose();
      w.R.noalias() += sigma * w.gu * w.gu.transpose();
    }
    if (w.A.rows() > 0) {
      const Work& next = work_[k + 1];
      const auto& F = d.dynamics_jacobian;
      w.A.topLeftCorner(s.nx_next, nx) = F.leftCols(nx);
      w.A.topRightCorner(s.nx_next, np) = F.rightCols(np);
      w.B.topRows(s.nx_next) = F.middleCols(nx, nu);
      w.PA.noalias() = next.P.lazyProduct(w.A);
      w.PB.noalias() = next.P.lazyProduct(w.B);
      w.Q.noalias() += w.A.transpose().lazyProduct(w.PA);
      w.S.noalias() += w.B.transpose().lazyProduct(w.PA);
      w.R.noalias() += w.B.transpose().lazyProduct(w.PB);
    }
    w.P = w.Q;
    if (nu > 0) {
      w.chol_R.compute(w.R);
      if (w.chol_R.info() != Eigen::Success) return false;
      w.M = w.S;
      w.chol_R.matrixL().solveInPlace(w.M);
      w.P.noalias() -= w.M.transpose().lazyProduct(w.M);
    }
  }
  chol_P0_.compute(work_.front().P);
  return chol_P0_.info() == Eigen::Success;
}

void RiccatiKkt::solve(ConstVec r_d, ConstVec r_rows, Vec dd, Vec dy) {
  const int np = layout_.num_parameters;
  const int last = static_cast<int>(layout_.stages.size()) - 1;
  // Backward: cost-to-go gradient s_k of the equality QP with linear term -r_d.
  for (int k = last; k >= 0; --k) {
    const auto& s = layout_.stages[k];
    Work& w = work_[k];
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
      w.h.noalias() += next.P.lazyProduct(w.b);
      w.q.noalias() += w.A.transpose().lazyProduct(w.h);
      w.r.noalias() += w.B.transpose().lazyProduct(w.h);
    }
    w.s = w.q;
    if (s.nu > 0) {
      w.t = w.r;
      w.chol_R.matrixL().solveInPlace(w.t);
      w.s.noalias() -= w.M.transpose().lazyProduct(w.t);
    }
  }
  // Forward: z_0 minimises the cost-to-go, then u_k = -L'^-1 (M z_k + t_k).
  Work& first = work_.front();
  first.z = -first.s;
  chol_P0_.solveInPlace(first.z);
  for (int k = 0; k <= last; ++k) {
    const auto& s = layout_.stages[k];
    Work& w = work_[k];
    if (s.nu > 0) {
      w.u = -w.t;
      w.u.noalias() -= w.M.lazyProduct(w.z);
      w.chol_R.matrixU().solveInPlace(w.u);
    }
    dd.segment(s.x_offset, s.nx) = w.z.head(s.nx);
    dd.segment(s.x_offset + s.nx, s.nu) = w.u;
    for (int i = 0; i < s.ng; ++i) dy[s.g_offset + i] = 0.0;
    if (k < last) {
      Work& next = work_[k + 1];
      next.z = w.b;
      next.z.noalias() += w.A.lazyProduct(w.z);
      next.z.noalias() += w.B.lazyProduct(w.u);
      // The defect multiplier is minus the costate of x_{k+1}.
      w.h = next.s;
      w.h.noalias() += next.P.lazyProduct(next.z);
      dy.segment(s.d_offset, s.nx_next) = -w.h.head(s.nx_next);
    }
  }
  dd.tail(np) = first.z.tail(np);
}

bool RiccatiKkt::is_convex(const std::vector<char>& fixed) {
  for (int i = 0; i < layout_.num_variables; ++i) check_variables_[i] = fixed[i] ? kFixedPenalty : -kConvexityMargin;
  return factor(check_variables_, zero_rows_);
}

void RiccatiKkt::hessian_times(ConstVec d, Vec out) const {
  const int np = layout_.num_parameters;
  out = delta_ * d;
  for (std::size_t k = 0; k < layout_.stages.size(); ++k) {
    const auto& s = layout_.stages[k];
    const int nxu = s.nx + s.nu, nw = nxu + np;
    w_.head(nxu) = d.segment(s.x_offset, nxu);
    w_.segment(nxu, np) = d.tail(np);
    hw_.head(nw).noalias() = data_[k].hessian.lazyProduct(w_.head(nw));
    out.segment(s.x_offset, nxu) += hw_.head(nxu);
    out.tail(np) += hw_.segment(nxu, np);
  }
}

void RiccatiKkt::jacobian_times(ConstVec d, Vec out) const {
  const int np = layout_.num_parameters;
  for (std::size_t k = 0; k < layout_.stages.size(); ++k) {
    const auto& s = layout_.stages[k];
    const int nxu = s.nx + s.nu, nw = nxu + np;
    w_.head(nxu) = d.segment(s.x_offset, nxu);
    w_.segment(nxu, np) = d.tail(np);
    out.segment(s.g_offset, s.ng).noalias() = data_[k].path_jacobian.lazyProduct(w_.head(nw));
    if (s.nx_next > 0) {
      out.segment(s.d_offset, s.nx_next) = d.segment(layout_.stages[k + 1].x_offset, s.nx_next);
      out.segment(s.d_offset, s.nx_next).noalias() -= data_[k].dynamics_jacobian.lazyProduct(w_.head(nw));
    }
  }
}

void RiccatiKkt::jacobian_transpose_times(ConstVec v, Vec out) const {
  const int np = layout_.num_parameters;
  out.setZero();
  for (std::size_t k = 0; k < layout_.stages.size(); ++k) {
    const auto& s = layout_.stages[k];
    const int nxu = s.nx + s.nu, nw = nxu + np;
    hw_.head(nw).noalias() = data_[k].path_jacobian.transpose().lazyProduct(v.segment(s.g_offset, s.ng));
    if (s.nx_next > 0) {
      hw_.head(nw).noalias() -= data_[k].dynamics_jacobian.transpose().lazyProduct(v.segment(s.d_offset, s.nx_next));
      out.segment(layout_.stages[k + 1].x_offset, s.nx_next) += v.segment(s.d_offset, s.nx_next);
    }
    out.segment(s.x_offset, nxu) += hw_.head(nxu);
    out.tail(np) += hw_.segment(nxu, np);
  }
}

}  // namespace springbok::offline_opt::sqp
