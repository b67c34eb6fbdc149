#include <Eigen/OrderingMethods>
#include <Eigen/SparseCore>
#include <algorithm>
#include <cmath>
#include <tuple>

#include "springbok/solver/qp.hpp"

namespace springbok::solver {

std::vector<int> SparseLdl::analyse(int n, const std::vector<int>& rows, const std::vector<int>& cols) {
  n_ = n;
  // Fill-reducing ordering of the symmetric pattern (diagonal included).
  std::vector<Eigen::Triplet<double, int>> triplets;
  for (std::size_t k = 0; k < rows.size(); ++k) {
    triplets.emplace_back(rows[k], cols[k], 1.0);
    triplets.emplace_back(cols[k], rows[k], 1.0);
  }
  for (int i = 0; i < n; ++i) triplets.emplace_back(i, i, 1.0);
  Eigen::SparseMatrix<double, Eigen::ColMajor, int> pattern(n, n);
  pattern.setFromTriplets(triplets.begin(), triplets.end());
  Eigen::PermutationMatrix<Eigen::Dynamic, Eigen::Dynamic, int> inverse_perm;
  Eigen::AMDOrdering<int>()(pattern, inverse_perm);
  perm_.assign(n, 0);
  inverse_.assign(n, 0);
  for (int k = 0; k < n; ++k) {
    perm_[inverse_perm.indices()[k]] = k;
    inverse_[k] = inverse_perm.indices()[k];
  }

  // Permuted upper-triangle CSC; each input pair maps to one slot.
  std::vector<std::tuple<int, int, int>> entries;  // (col, row, input index)
  for (std::size_t k = 0; k < rows.size(); ++k) {
    const int a = perm_[rows[k]], b = perm_[cols[k]];
    entries.emplace_back(std::max(a, b), std::min(a, b), static_cast<int>(k));
  }
  std::sort(entries.begin(), entries.end());
  std::vector<int> slot(rows.size());
  col_start_.assign(n + 1, 0);
  row_index_.clear();
  int last_col = -1, last_row = -1;
  for (const auto& [c, r, k] : entries) {
    if (c != last_col || r != last_row) {
      row_index_.push_back(r);
      ++col_start_[c + 1];
      last_col = c;
      last_row = r;
    }
    slot[k] = static_cast<int>(row_index_.size()) - 1;
  }
  for (int j = 0; j < n; ++j) col_start_[j + 1] += col_start_[j];
  values_.setZero(static_cast<Eigen::Index>(row_index_.size()));

  // Elimination tree and column counts of L.
  parent_.assign(n, -1);
  l_count_.assign(n, 0);
  flag_.assign(n, -1);
  for (int k = 0; k < n; ++k) {
    flag_[k] = k;
    for (int p = col_start_[k]; p < col_start_[k + 1]; ++p) {
      for (int i = row_index_[p]; i < k && flag_[i] != k; i = parent_[i]) {
        if (parent_[i] == -1) parent_[i] = k;
        ++l_count_[i];
        flag_[i] = k;
      }
    }
  }
  l_start_.assign(n + 1, 0);
  for (int k = 0; k < n; ++k) l_start_[k + 1] = l_start_[k] + l_count_[k];
  l_index_.assign(l_start_[n], 0);
  l_values_.setZero(l_start_[n]);
  diag_.setZero(n);
  y_.setZero(n);
  work_.setZero(n);
  pattern_.assign(n, 0);
  return slot;
}

bool SparseLdl::factor() {
  negative_ = 0;
  for (int k = 0; k < n_; ++k) {
    // Row k of L: solve L(0:k-1, 0:k-1) y = A(0:k-1, k) along the tree's reach.
    y_[k] = 0.0;
    int top = n_;
    flag_[k] = k;
    l_count_[k] = 0;
    for (int p = col_start_[k]; p < col_start_[k + 1]; ++p) {
      int i = row_index_[p];
      y_[i] += values_[p];
      int len = 0;
      for (; flag_[i] != k; i = parent_[i]) {
        pattern_[len++] = i;
        flag_[i] = k;
      }
      while (len > 0) pattern_[--top] = pattern_[--len];
    }
    diag_[k] = y_[k];
    y_[k] = 0.0;
    for (; top < n_; ++top) {
      const int i = pattern_[top];
      const double yi = y_[i];
      y_[i] = 0.0;
      const int end = l_start_[i] + l_count_[i];
      for (int p = l_start_[i]; p < end; ++p) y_[l_index_[p]] -= l_values_[p] * yi;
      const double l_ki = yi / diag_[i];
      diag_[k] -= l_ki * yi;
      l_index_[end] = k;
      l_values_[end] = l_ki;
      ++l_count_[i];
    }
    if (diag_[k] == 0.0 || !std::isfinite(diag_[k])) return false;
    if (diag_[k] < 0.0) ++negative_;
  }
  return true;
}

void SparseLdl::solve(Vec b) const {
  for (int i = 0; i < n_; ++i) work_[perm_[i]] = b[i];
  for (int j = 0; j < n_; ++j)
    for (int p = l_start_[j]; p < l_start_[j + 1]; ++p) work_[l_index_[p]] -= l_values_[p] * work_[j];
  for (int j = 0; j < n_; ++j) work_[j] /= diag_[j];
  for (int j = n_ - 1; j >= 0; --j)
    for (int p = l_start_[j]; p < l_start_[j + 1]; ++p) work_[j] -= l_values_[p] * work_[l_index_[p]];
  for (int i = 0; i < n_; ++i) b[i] = work_[perm_[i]];
}

void SparseLdl::multiply(ConstVec x, Vec y) const {
  y.setZero();
  for (int j = 0; j < n_; ++j)
    for (int p = col_start_[j]; p < col_start_[j + 1]; ++p) {
      const int i = row_index_[p], oi = inverse_[i], oj = inverse_[j];
      y[oi] += values_[p] * x[oj];
      if (i != j) y[oj] += values_[p] * x[oi];
    }
}

namespace {
constexpr double kStaticPrimalRegularisation = 1e-9;  // keeps pivots of singular H away from 0
constexpr double kEqualityRegularisation = 1e-9;      // -eps I: quasi-definite for any ordering
constexpr double kTinySigma = 1e-20;                  // inequality rows without active barrier
constexpr double kConvexityMargin = 1e-8;             // curvature below this counts as singular
}  // namespace

SparseKkt::SparseKkt(int n, int m, const std::vector<int>& hess_rows, const std::vector<int>& hess_cols,
                     const std::vector<int>& jac_rows, const std::vector<int>& jac_cols, std::vector<char> equality_rows,
                     std::vector<char> fixed_variables)
    : n_(n), m_(m), hess_rows_(hess_rows), hess_cols_(hess_cols), jac_rows_(jac_rows), jac_cols_(jac_cols),
      equality_(std::move(equality_rows)), fixed_(std::move(fixed_variables)) {
  if (fixed_.empty()) fixed_.assign(n, 0);
  for (int i = 0; i < n; ++i)
    if (fixed_[i]) fixed_index_.push_back(i);
  nf_ = static_cast<int>(fixed_index_.size());
  const int size = n + m + nf_;
  std::vector<int> rows, cols;
  for (std::size_t k = 0; k < hess_rows.size(); ++k) rows.push_back(hess_rows[k]), cols.push_back(hess_cols[k]);
  for (int i = 0; i < size; ++i) rows.push_back(i), cols.push_back(i);
  for (std::size_t k = 0; k < jac_rows.size(); ++k) rows.push_back(n + jac_rows[k]), cols.push_back(jac_cols[k]);
  for (int j = 0; j < nf_; ++j) rows.push_back(n + m + j), cols.push_back(fixed_index_[j]);
  const std::vector<int> slot = ldl_.analyse(size, rows, cols);
  const auto nh = hess_rows.size(), nj = jac_rows.size();
  hess_slot_.assign(slot.begin(), slot.begin() + static_cast<long>(nh));
  diag_slot_.assign(slot.begin() + static_cast<long>(nh), slot.begin() + static_cast<long>(nh) + size);
  jac_slot_.assign(slot.begin() + static_cast<long>(nh) + size, slot.begin() + static_cast<long>(nh + nj) + size);
  fixed_slot_.assign(slot.begin() + static_cast<long>(nh + nj) + size, slot.end());
  hess_values_.setZero(static_cast<Eigen::Index>(nh));
  jac_values_.setZero(static_cast<Eigen::Index>(nj));
  for (Eigen::VectorXd* v : {&regularisation_diff_, &rhs_, &sol_, &residual_}) v->setZero(size);
  check_sigma_var_.setZero(n);
  check_sigma_row_.setConstant(m, kTinySigma);
  for (int i = 0; i < n; ++i) regularisation_diff_[i] = kStaticPrimalRegularisation;
  for (int i = 0; i < m; ++i) regularisation_diff_[n + i] = equality_[i] ? -kEqualityRegularisation : 0.0;
  for (int j = 0; j < nf_; ++j) regularisation_diff_[n + m + j] = -kEqualityRegularisation;
}

void SparseKkt::assemble(ConstVec sigma_variables, ConstVec sigma_rows) {
  Eigen::VectorXd& v = ldl_.values();
  v.setZero();
  for (std::size_t k = 0; k < hess_slot_.size(); ++k) v[hess_slot_[k]] += hess_values_[static_cast<Eigen::Index>(k)];
  for (std::size_t k = 0; k < jac_slot_.size(); ++k) v[jac_slot_[k]] += jac_values_[static_cast<Eigen::Index>(k)];
  for (int i = 0; i < n_; ++i) v[diag_slot_[i]] += delta_ + sigma_variables[i] + regularisation_diff_[i];
  for (int i = 0; i < m_; ++i)
    v[diag_slot_[n_ + i]] += equality_[i] ? regularisation_diff_[n_ + i] : -1.0 / std::max(sigma_rows[i], kTinySigma);
  for (int j = 0; j < nf_; ++j) {
    v[fixed_slot_[j]] += 1.0;
    v[diag_slot_[n_ + m_ + j]] += regularisation_diff_[n_ + m_ + j];
  }
}

bool SparseKkt::factor(ConstVec sigma_variables, ConstVec sigma_rows) {
  assemble(sigma_variables, sigma_rows);
  return ldl_.factor();
}

bool SparseKkt::factor_convex(ConstVec sigma_variables, ConstVec sigma_rows) {
  return factor(sigma_variables, sigma_rows) && ldl_.negative_pivots() == m_ + nf_;
}

void SparseKkt::solve(ConstVec r_d, ConstVec r_rows, ConstVec r_fixed, Vec dd, Vec dy, Vec dz) {
  rhs_.head(n_) = r_d;
  for (int i = 0; i < m_; ++i) rhs_[n_ + i] = equality_[i] ? r_rows[i] : 0.0;
  for (int j = 0; j < nf_; ++j) rhs_[n_ + m_ + j] = r_fixed[fixed_index_[j]];
  sol_ = rhs_;
  ldl_.solve(sol_);
  // Iterative refinement against the unregularised matrix.
  for (int pass = 0; pass < 2; ++pass) {
    ldl_.multiply(sol_, residual_);
    residual_ = rhs_ - residual_ + regularisation_diff_.cwiseProduct(sol_);
    ldl_.solve(residual_);
    sol_ += residual_;
  }
  dd = sol_.head(n_);
  for (int i = 0; i < m_; ++i) dy[i] = equality_[i] ? sol_[n_ + i] : 0.0;
  dz.setZero();
  for (int j = 0; j < nf_; ++j) dz[fixed_index_[j]] = sol_[n_ + m_ + j];
}

bool SparseKkt::is_convex(ConstVec w_variables, ConstVec w_rows) {
  // Without the static regularisation and shifted by -margin: a singular reduced
  // Hessian must fail the test. Inertia does not depend on the pivot order.
  // Exact fixed variables are rows of the system already: no weight for them.
  for (int i = 0; i < n_; ++i) check_sigma_var_[i] = (fixed_[i] ? 0.0 : w_variables[i]) - kConvexityMargin - kStaticPrimalRegularisation;
  for (int i = 0; i < m_; ++i) check_sigma_row_[i] = std::max(w_rows[i], kTinySigma);
  assemble(check_sigma_var_, check_sigma_row_);
  // Inertia (n, m + nf): one negative pivot per constraint row, none for the variables.
  return ldl_.factor() && ldl_.negative_pivots() == m_ + nf_;
}

void SparseKkt::hessian_times(ConstVec d, Vec out) const {
  out = delta_ * d;
  for (std::size_t k = 0; k < hess_rows_.size(); ++k) {
    const int r = hess_rows_[k], c = hess_cols_[k];
    const double h = hess_values_[static_cast<Eigen::Index>(k)];
    out[r] += h * d[c];
    if (r != c) out[c] += h * d[r];
  }
}

void SparseKkt::jacobian_times(ConstVec d, Vec out) const {
  out.setZero();
  for (std::size_t k = 0; k < jac_rows_.size(); ++k) out[jac_rows_[k]] += jac_values_[static_cast<Eigen::Index>(k)] * d[jac_cols_[k]];
}

void SparseKkt::jacobian_transpose_times(ConstVec v, Vec out) const {
  out.setZero();
  for (std::size_t k = 0; k < jac_rows_.size(); ++k) out[jac_cols_[k]] += jac_values_[static_cast<Eigen::Index>(k)] * v[jac_rows_[k]];
}

}  // namespace springbok::solver
