#include "riccati_kernels.hpp"

namespace springbok::solver {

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

}  // namespace springbok::solver
