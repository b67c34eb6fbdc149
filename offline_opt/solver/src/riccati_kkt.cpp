#include "riccati_kernels.hpp"

namespace springbok::solver {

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

}  // namespace springbok::solver
