#pragma once
// Convex QP  min 1/2 d'(H + delta I)d + g'd  s.t.  r_lo <= A d <= r_hi,  d_lo <= d <= d_hi
// solved by a primal-dual interior point (Mehrotra predictor-corrector). Rows the
// linear-algebra backend marks as equalities are kept exact; every other row and
// bound gets slacks, and two-sided ones with r_lo == r_hi are relaxed by
// `equality_relaxation` (as Ipopt's bound_relax_factor). The Newton system, after
// eliminating slacks and bound multipliers, is
//   (H + delta I + Sigma_d + A_I' Sigma_r A_I) dd + A_E' dy = r_d,   A_E dd = r_E
// and is solved by a backend: SparseKkt (sparse LDL' of the augmented system, any
// sparsity) or RiccatiKkt (stage-wise Riccati recursion, OCP structure).
// All memory is taken at set-up; solve() does not allocate.
#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <vector>

#include "springbok/offline_opt/sqp/nlp.hpp"
#include "springbok/offline_opt/sqp/ocp.hpp"

namespace springbok::offline_opt::sqp {

class QpKktSystem {
 public:
  virtual ~QpKktSystem() = default;
  virtual int num_variables() const = 0;
  virtual int num_rows() const = 0;
  virtual bool row_is_equality(int row) const = 0;
  virtual void set_regularisation(double delta) = 0;
  virtual double regularisation() const = 0;
  virtual void hessian_times(ConstVec d, Vec out) const = 0;  ///< (H + delta I) d
  virtual void jacobian_times(ConstVec d, Vec out) const = 0;
  virtual void jacobian_transpose_times(ConstVec v, Vec out) const = 0;
  /// Factorises the Newton matrix; false if it is singular or not quasi-definite.
  virtual bool factor(ConstVec sigma_variables, ConstVec sigma_rows) = 0;
  /// Solves with the last factorisation; dy is set for equality rows, zero elsewhere.
  virtual void solve(ConstVec r_d, ConstVec r_rows, Vec dd, Vec dy) = 0;
  /// Is H + delta I positive definite on the null space of the equality rows and of
  /// the variables fixed by `fixed` (1 = fixed)? The SQP's inertia test.
  virtual bool is_convex(const std::vector<char>& fixed) = 0;
};

enum class QpStatus { solved, infeasible, iteration_limit, numerical_failure };
const char* to_string(QpStatus s);

struct QpOptions {
  double tolerance = 1e-9;
  int max_iterations = 100;
  double equality_relaxation = 1e-8;  ///< relative half-width for r_lo == r_hi inequality rows
};

class InteriorPointQp {
 public:
  InteriorPointQp() = default;
  InteriorPointQp(int num_variables, int num_rows) { setup(num_variables, num_rows); }
  void setup(int num_variables, int num_rows);
  QpStatus solve(QpKktSystem& kkt, ConstVec g, ConstVec d_lo, ConstVec d_hi, ConstVec r_lo, ConstVec r_hi,
                 const QpOptions& options = {});
  const Eigen::VectorXd& primal() const { return d_; }
  /// Lagrangian  q(d) + lambda'(A d) + z'd: lambda > 0 at active upper, < 0 at lower.
  const Eigen::VectorXd& row_multipliers() const { return lambda_; }
  const Eigen::VectorXd& variable_multipliers() const { return z_; }
  int iterations() const { return iterations_; }

 private:
  // Slack pairs of one kind of inequality: simple bounds or general rows.
  struct Sides {
    Eigen::VectorXd lo, hi, s_lo, z_lo, s_hi, z_hi, ds_lo, dz_lo, ds_hi, dz_hi, r_lo, r_hi, rc_lo, rc_hi, sigma, q, value,
        dvalue;
    std::vector<char> has_lo, has_hi;
    void resize(int n);
  };
  void initialise(Sides& s) const;
  double complementarity_sum(const Sides& s, int& count) const;
  void residuals(Sides& s) const;
  void condense(Sides& s) const;
  void recover(Sides& s) const;
  double max_step(const Sides& s, bool primal) const;
  double step_complementarity(const Sides& s, double ap, double ad) const;
  void corrector_rhs(Sides& s, double target) const;
  void take_step(Sides& s, double a) const;
  bool farkas_certificate(QpKktSystem& kkt);
  void combine_multipliers();

  int n_ = 0, m_ = 0, iterations_ = 0;
  Sides var_, row_;
  std::vector<char> exact_row_, no_exact_var_;
  Eigen::VectorXd d_, y_, lambda_, z_, g_, r_d_, r_e_, rhs_d_, rhs_e_, dd_, dy_, work_n_, work_m_;
};

/// Sparse LDL' (up-looking, elimination tree; after T. Davis' LDL) of a symmetric
/// matrix given by its upper-triangle pattern, with a fill-reducing AMD ordering
/// computed at set-up. factor() and solve() do not allocate.
class SparseLdl {
 public:
  /// Pattern as (row, col) pairs of the *original* matrix (either triangle; duplicates
  /// allowed). Returns for each pair the slot of values() it accumulates into.
  std::vector<int> analyse(int n, const std::vector<int>& rows, const std::vector<int>& cols);
  Eigen::VectorXd& values() { return values_; }
  /// Numeric factorisation of the current values(); false on a zero/non-finite pivot.
  bool factor();
  int negative_pivots() const { return negative_; }
  void solve(Vec b) const;  ///< in place, original ordering
  void multiply(ConstVec x, Vec y) const;  ///< y = A x with the current values()
  int size() const { return n_; }

 private:
  int n_ = 0, negative_ = 0;
  std::vector<int> perm_, inverse_, col_start_, row_index_;  // permuted upper CSC of A
  Eigen::VectorXd values_;
  std::vector<int> parent_, l_start_, l_count_, l_index_, flag_, pattern_;
  Eigen::VectorXd l_values_, diag_, y_;
  mutable Eigen::VectorXd work_;
};

/// KKT backend for general sparse QPs: the augmented system
///   [H + delta I + Sigma_d   A_E'    A_I'       ] [dd]   [r_d]
///   [A_E                    -eps I              ] [dy] = [r_E]
///   [A_I                            -Sigma_r^-1 ] [dv]   [ 0 ]
/// by SparseLdl with iterative refinement. Rows with row_is_equality are A_E.
class SparseKkt final : public QpKktSystem {
 public:
  SparseKkt(int n, int m, const std::vector<int>& hess_rows, const std::vector<int>& hess_cols, const std::vector<int>& jac_rows,
            const std::vector<int>& jac_cols, std::vector<char> equality_rows);
  Eigen::VectorXd& hessian_values() { return hess_values_; }
  Eigen::VectorXd& jacobian_values() { return jac_values_; }
  int num_variables() const override { return n_; }
  int num_rows() const override { return m_; }
  bool row_is_equality(int row) const override { return equality_[row] != 0; }
  void set_regularisation(double delta) override { delta_ = delta; }
  double regularisation() const override { return delta_; }
  void hessian_times(ConstVec d, Vec out) const override;
  void jacobian_times(ConstVec d, Vec out) const override;
  void jacobian_transpose_times(ConstVec v, Vec out) const override;
  bool factor(ConstVec sigma_variables, ConstVec sigma_rows) override;
  void solve(ConstVec r_d, ConstVec r_rows, Vec dd, Vec dy) override;
  bool is_convex(const std::vector<char>& fixed) override;

 private:
  void assemble(ConstVec sigma_variables, ConstVec sigma_rows);
  int n_, m_;
  double delta_ = 0.0;
  std::vector<int> hess_rows_, hess_cols_, jac_rows_, jac_cols_, hess_slot_, jac_slot_, diag_slot_;
  std::vector<char> equality_;
  // regularisation_diff_: what factor() adds to the diagonal beyond delta and Sigma.
  Eigen::VectorXd hess_values_, jac_values_, regularisation_diff_, rhs_, sol_, residual_, check_sigma_var_, check_sigma_row_;
  SparseLdl ldl_;
};

/// KKT backend for OCP-structured QPs in the OcpLayout ordering. Dynamics defect rows
/// are the exact equalities, eliminated by a Riccati recursion over the state
/// augmented with the parameters (p_{k+1} = p_k); path rows are inequalities whose
/// barrier terms are condensed into the stage Hessians. Cost O(N (nx+np+nu)^3).
class RiccatiKkt final : public QpKktSystem {
 public:
  struct StageData {  // filled by the user of the backend, w = (x, u, p)
    Eigen::MatrixXd hessian;            ///< nw x nw, full symmetric, Lagrangian
    Eigen::MatrixXd dynamics_jacobian;  ///< nx_{k+1} x nw, dF/dw
    Eigen::MatrixXd path_jacobian;      ///< ng x nw
  };
  explicit RiccatiKkt(OcpLayout layout);
  StageData& stage(int k) { return data_[k]; }
  const OcpLayout& layout() const { return layout_; }
  int num_variables() const override { return layout_.num_variables; }
  int num_rows() const override { return layout_.num_constraints; }
  bool row_is_equality(int row) const override { return equality_[row] != 0; }
  void set_regularisation(double delta) override { delta_ = delta; }
  double regularisation() const override { return delta_; }
  void hessian_times(ConstVec d, Vec out) const override;
  void jacobian_times(ConstVec d, Vec out) const override;
  void jacobian_transpose_times(ConstVec v, Vec out) const override;
  bool factor(ConstVec sigma_variables, ConstVec sigma_rows) override;
  void solve(ConstVec r_d, ConstVec r_rows, Vec dd, Vec dy) override;
  bool is_convex(const std::vector<char>& fixed) override;

 private:
  struct Work {  // z = (x, p) augmented state, nz = nx + np
    Eigen::MatrixXd Q, S, R, A, B, P, PA, PB, M;
    Eigen::LLT<Eigen::MatrixXd> chol_R;
    Eigen::VectorXd gz, gu, q, r, s, t, b, h, z, u;
  };
  OcpLayout layout_;
  double delta_ = 0.0;
  std::vector<StageData> data_;
  std::vector<Work> work_;
  std::vector<char> equality_;
  Eigen::LLT<Eigen::MatrixXd> chol_P0_;
  mutable Eigen::VectorXd w_, hw_;
  Eigen::VectorXd check_variables_, zero_rows_;
};

}  // namespace springbok::offline_opt::sqp
