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
#include <cstddef>
#include <new>
#include <vector>

#include "springbok/solver/nlp.hpp"
#include "springbok/solver/ocp.hpp"

namespace springbok::solver {

class QpKktSystem {
 public:
  virtual ~QpKktSystem() = default;
  virtual int num_variables() const = 0;
  virtual int num_rows() const = 0;
  virtual bool row_is_equality(int row) const = 0;
  /// Variables the backend keeps exact when the QP fixes them (d_lo == d_hi): they get
  /// no slacks, the Newton system has the rows  e_i' dd = r_fixed_i  with multipliers
  /// dz_i instead. Backends without this return false and see relaxed bounds.
  virtual bool variable_is_fixed(int /*variable*/) const { return false; }
  virtual void set_regularisation(double delta) = 0;
  virtual double regularisation() const = 0;
  virtual void hessian_times(ConstVec d, Vec out) const = 0;  ///< (H + delta I) d
  virtual void jacobian_times(ConstVec d, Vec out) const = 0;
  virtual void jacobian_transpose_times(ConstVec v, Vec out) const = 0;
  /// Factorises the Newton matrix; false if it is singular or not quasi-definite.
  virtual bool factor(ConstVec sigma_variables, ConstVec sigma_rows) = 0;
  /// factor(), and false unless the Newton matrix's reduced Hessian (on the null space
  /// of the exact rows) is positive definite: the interior point's inertia test.
  virtual bool factor_convex(ConstVec sigma_variables, ConstVec sigma_rows) { return factor(sigma_variables, sigma_rows); }
  /// Solves with the last factorisation; dy is set for equality rows, zero elsewhere;
  /// dz for the fixed variables (r_fixed their prescribed steps), zero elsewhere.
  virtual void solve(ConstVec r_d, ConstVec r_rows, ConstVec r_fixed, Vec dd, Vec dy, Vec dz) = 0;
  /// Is H + delta I + diag(w_variables) + A_I' diag(w_rows) A_I positive definite on the
  /// null space of the equality rows (and of the exact fixed variables)? The SQP's
  /// inertia test: the weights play the role of the barrier terms of the nearly active
  /// bounds and rows in Ipopt's test on its barrier KKT matrix (0: free).
  virtual bool is_convex(ConstVec w_variables, ConstVec w_rows) = 0;
};

enum class QpStatus { solved, infeasible, iteration_limit, numerical_failure };
const char* to_string(QpStatus s);

struct QpOptions {
  double tolerance = 1e-9;
  int max_iterations = 100;
  double equality_relaxation = 1e-8;  ///< relative half-width for r_lo == r_hi inequality rows
  /// > 0: start from the previous solve's slacks and multipliers (same problem shape,
  /// bounds shifted by the SQP step), each pushed to at least this value.
  double warm_start_push = 0.0;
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
    std::vector<int> active;  ///< entries with a finite side (capacity reserved at set-up)
    void resize(int n);
    void collect_active();
  };
  void initialise(Sides& s) const;
  void warm_start(Sides& s, double push) const;
  int finite_bound_sides(const Sides& s) const;
  double residuals(Sides& s, double& complementarity) const;
  void condense(Sides& s) const;
  void recover(Sides& s, double& ap, double& ad) const;
  double step_complementarity(const Sides& s, double ap, double ad) const;
  void predictor_rhs(Sides& s) const;
  void corrector_rhs(Sides& s, double target) const;
  void take_step(Sides& s, double a) const;
  bool farkas_certificate(QpKktSystem& kkt);
  void combine_multipliers();

  int n_ = 0, m_ = 0, iterations_ = 0;
  Sides var_, row_;
  std::vector<char> exact_row_, exact_var_;
  // y_: multipliers of the exact rows; zf_, r_f_: of the exact (fixed) variables.
  Eigen::VectorXd d_, y_, zf_, lambda_, z_, g_, r_d_, r_e_, r_f_, rhs_d_, rhs_e_, rhs_f_, dd_, dy_, dzf_, work_n_, work_m_;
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
///   [H + delta I + Sigma_d   A_E'    A_I'          E_F'  ] [dd]   [r_d]
///   [A_E                    -eps I                       ] [dy] = [r_E]
///   [A_I                            -Sigma_r^-1          ] [dv]   [ 0 ]
///   [E_F                                         -eps I  ] [dz]   [r_F]
/// by SparseLdl with iterative refinement. Rows with row_is_equality are A_E; E_F
/// selects the fixed variables (their rows e_i' dd = r_F,i, multipliers dz_i).
class SparseKkt final : public QpKktSystem {
 public:
  SparseKkt(int n, int m, const std::vector<int>& hess_rows, const std::vector<int>& hess_cols, const std::vector<int>& jac_rows,
            const std::vector<int>& jac_cols, std::vector<char> equality_rows, std::vector<char> fixed_variables = {});
  Eigen::VectorXd& hessian_values() { return hess_values_; }
  Eigen::VectorXd& jacobian_values() { return jac_values_; }
  int num_variables() const override { return n_; }
  int num_rows() const override { return m_; }
  bool row_is_equality(int row) const override { return equality_[row] != 0; }
  bool variable_is_fixed(int variable) const override { return fixed_[variable] != 0; }
  void set_regularisation(double delta) override { delta_ = delta; }
  double regularisation() const override { return delta_; }
  void hessian_times(ConstVec d, Vec out) const override;
  void jacobian_times(ConstVec d, Vec out) const override;
  void jacobian_transpose_times(ConstVec v, Vec out) const override;
  bool factor(ConstVec sigma_variables, ConstVec sigma_rows) override;
  /// The quasi-definite matrix's inertia: one negative pivot per row and fixed variable.
  bool factor_convex(ConstVec sigma_variables, ConstVec sigma_rows) override;
  void solve(ConstVec r_d, ConstVec r_rows, ConstVec r_fixed, Vec dd, Vec dy, Vec dz) override;
  bool is_convex(ConstVec w_variables, ConstVec w_rows) override;

 private:
  void assemble(ConstVec sigma_variables, ConstVec sigma_rows);
  int n_, m_, nf_ = 0;  // nf_: fixed variables, rows n + m + j of the augmented matrix
  double delta_ = 0.0;
  std::vector<int> hess_rows_, hess_cols_, jac_rows_, jac_cols_, hess_slot_, jac_slot_, diag_slot_, fixed_index_, fixed_slot_;
  std::vector<char> equality_, fixed_;
  // regularisation_diff_: what factor() adds to the diagonal beyond delta and Sigma.
  Eigen::VectorXd hess_values_, jac_values_, regularisation_diff_, rhs_, sol_, residual_, check_sigma_var_, check_sigma_row_;
  SparseLdl ldl_;
};

using MatView = Eigen::Map<Eigen::MatrixXd>;
using VecView = Eigen::Map<Eigen::VectorXd>;
inline MatView no_matrix() { return MatView(nullptr, 0, 0); }
inline VecView no_vector() { return VecView(nullptr, 0); }

/// One zeroed block of memory for many small matrices and vectors (views): a first
/// pass only counts their sizes (`counting`), start_placing() allocates the block, a
/// second pass points the views into it. One allocation instead of one per matrix: at
/// ~40 matrices and vectors per stage, those allocations were a third of a
/// double-integrator N = 1000 solve (set-up included).
struct ViewArena {
  std::vector<double> memory;
  std::size_t used = 0;
  bool counting = true;
  void place(MatView& m, Eigen::Index rows, Eigen::Index cols) {
    if (!counting) new (&m) MatView(memory.data() + used, rows, cols);
    used += static_cast<std::size_t>(rows * cols);
  }
  void place(VecView& v, Eigen::Index size) {
    if (!counting) new (&v) VecView(memory.data() + used, size);
    used += static_cast<std::size_t>(size);
  }
  void start_placing() {
    memory.assign(used, 0.0);
    used = 0;
    counting = false;
  }
};

/// Rank-revealing elimination of a small equality system  G_u u + G_z z = g  (m rows):
/// Gaussian elimination with complete pivoting on the u columns, then on the z columns
/// of the rows left without u. Afterwards
///   u = T z + N v + T_g g                (v: the nu - rank_u free directions)
///   Gamma z = W g                        (rank_z rows that only constrain z)
/// and the remaining m - rank_u - rank_z rows are redundant. All storage is sized at
/// set-up for at most m_max rows; run() does not allocate.
struct StageElimination {
  MatView G = no_matrix();  ///< m_max x (nu + nz): [G_u | G_z], overwritten by the eliminated rows
  MatView E = no_matrix();  ///< m_max x m_max: the row operations (eliminated rows = E * original)
  MatView T = no_matrix(), N = no_matrix(), Tg = no_matrix(), Y = no_matrix();
  std::vector<int> perm;     ///< u column j of the eliminated rows is original u[perm[j]]
  std::vector<char> used_z;  ///< z columns already pivoted
  VecView scale = no_vector();  ///< u_scale in pivot order
  int nu = 0, nz = 0, m = 0, rank_u = 0, rank_z = 0;
  /// Sizes for at most m_max rows, storage from `arena` (zeroed).
  void resize(int m_max, int num_u, int num_z, ViewArena& arena);
  /// Eliminates the first m rows of G. Control pivots are chosen by |G_ij| * u_scale_j:
  /// with u_scale = R_jj^-1/2 the pivots are the controls that are cheap to move, so a
  /// control with a huge barrier weight (a fixed control) is not expressed through
  /// the others, which would bury their curvature under its weight's rounding.
  void run(ConstVec u_scale);
  auto gamma() const { return G.block(rank_u, nu, rank_z, nz); }
  auto w() const { return E.block(rank_u, 0, rank_z, m); }
  /// Multipliers nu of the original rows from the u-stationarity residual rho
  /// (rho = G_u' nu) and the multipliers mu of the Gamma rows.
  void multipliers(ConstVec rho, ConstVec mu, Vec out, Vec work) const;
};

/// KKT backend for OCP-structured QPs in the OcpLayout ordering. Dynamics defect rows
/// and the path rows marked as equalities are exact: each stage's equalities (and the
/// state constraints handed back by the next stage) are eliminated by StageElimination
/// against the controls; what only constrains the state is passed to the previous
/// stage through the dynamics (FATROP's treatment). The Riccati recursion runs over the
/// state augmented with the parameters (p_{k+1} = p_k) on the remaining control
/// directions; inequality rows enter as barrier terms condensed into the stage
/// Hessians. Cost O(N (nx+np+nu)^3).
class RiccatiKkt final : public QpKktSystem {
 public:
  struct StageData {  // filled by the user of the backend, w = (x, u, p)
    Eigen::MatrixXd hessian;            ///< nw x nw, full symmetric, Lagrangian
    Eigen::MatrixXd dynamics_jacobian;  ///< nx_{k+1} x nw, dF/dw
    Eigen::MatrixXd path_jacobian;      ///< ng x nw
  };
  /// `equality_rows` (empty, or one flag per flat constraint row): path rows to keep
  /// exact. Defect rows are always exact. `fixed_variables` (empty, or one flag per
  /// flat variable): variables the QPs fix (d_lo == d_hi), kept as exact rows
  /// e_i' w_k = c of their stage's elimination (a parameter at stage 0).
  explicit RiccatiKkt(OcpLayout layout, const std::vector<char>& equality_rows = {},
                      const std::vector<char>& fixed_variables = {});
  RiccatiKkt(const RiccatiKkt&) = delete;  // the stage views point into this object's arena
  RiccatiKkt& operator=(const RiccatiKkt&) = delete;
  StageData& stage(int k) { return data_[k]; }
  const OcpLayout& layout() const { return layout_; }
  /// true: every stage runs the run-time-size kernels; false (as constructed): the
  /// stages whose shape is in kStageShapes (riccati_kkt.cpp) run its fixed-size
  /// instance. Both must give the same bits (tested); this switch exists for that test.
  void use_run_time_size_kernels(bool on);
  int stages_on_fixed_size_kernels() const;
  int num_variables() const override { return layout_.num_variables; }
  int num_rows() const override { return layout_.num_constraints; }
  bool row_is_equality(int row) const override { return equality_[row] != 0; }
  bool variable_is_fixed(int variable) const override { return fixed_[variable] != 0; }
  void set_regularisation(double delta) override { delta_ = delta; }
  double regularisation() const override { return delta_; }
  void hessian_times(ConstVec d, Vec out) const override;
  void jacobian_times(ConstVec d, Vec out) const override;
  void jacobian_transpose_times(ConstVec v, Vec out) const override;
  bool factor(ConstVec sigma_variables, ConstVec sigma_rows) override;
  void solve(ConstVec r_d, ConstVec r_rows, ConstVec r_fixed, Vec dd, Vec dy, Vec dz) override;
  bool is_convex(ConstVec w_variables, ConstVec w_rows) override;

 private:
  struct Work {  // z = (x, p) augmented state, nz = nx + np; v: free control directions
    MatView Q = no_matrix(), S = no_matrix(), R = no_matrix(), A = no_matrix(), B = no_matrix(), P = no_matrix(),
            PA = no_matrix(), PB = no_matrix(), M = no_matrix(), L = no_matrix(), RT = no_matrix(), RN = no_matrix();
    VecView gz = no_vector(), gu = no_vector(), q = no_vector(), r = no_vector(), s = no_vector(), t = no_vector(),
            b = no_vector(), h = no_vector(), z = no_vector(), u = no_vector(), v = no_vector(), t0 = no_vector(),
            rt = no_vector(), rho = no_vector(), g = no_vector(), gamma = no_vector(), mu = no_vector(),
            nu_rows = no_vector(), work = no_vector();
    std::vector<int> equality_rows;  ///< local indices of the exact path rows
    // Fixed variables of the stage: their column in the elimination's [u | z] and their
    // flat index. Their rows follow the path equalities in the elimination.
    std::vector<int> fixed_columns, fixed_variables;
    StageElimination elim;
    int nv = 0;     ///< free control directions after the elimination
    int m_max = 0;  ///< rows the elimination has room for
    int shape = 0;  ///< index of the stage's (nz, nu, nz_{k+1}) in kStageShapes, 0: other sizes
    int fixed_shape = 0;  ///< the shape matched at construction (shape is 0 or this)
  };
  // Stage kernels: sizes fixed at compile time for the shapes of kStageShapes.
  template <int Shape>
  bool factor_stage(int k, ConstVec sigma_variables, ConstVec sigma_rows);
  template <int Shape>
  void backward_stage(int k, ConstVec r_d, ConstVec r_rows, ConstVec r_fixed);
  template <int Shape>
  void forward_stage(int k, Vec dd, Vec dy, Vec dz);
  template <int Shape>
  void gather_w(int k, ConstVec d) const;
  template <int Shape>
  void scatter_add_hw(int k, Vec out) const;
  template <int Shape>
  void hessian_stage(int k, ConstVec d, Vec out) const;
  template <int Shape>
  void jacobian_stage(int k, ConstVec d, Vec out) const;
  template <int Shape>
  void jacobian_transpose_stage(int k, ConstVec v, Vec out) const;
  OcpLayout layout_;
  double delta_ = 0.0;
  std::vector<StageData> data_;
  std::vector<Work> work_;
  ViewArena arena_;  ///< storage of the Work matrices and vectors and of elim0_
  std::vector<char> equality_, fixed_;
  // Initial augmented state: min 1/2 z'P_0 z + s_0'z  s.t. Gamma_0 z = gamma_0.
  StageElimination elim0_;
  Eigen::MatrixXd L0_, PN0_;
  Eigen::VectorXd z0_t_, z0_r_, z0_v_, z0_rho_, z0_work_;
  int nv0_ = 0;
  mutable Eigen::VectorXd w_, hw_;
  Eigen::VectorXd check_variables_, check_rows_;
  // Iterative refinement (only with path equalities): the last factor()'s barrier weights.
  void solve_once(ConstVec r_d, ConstVec r_rows, ConstVec r_fixed, Vec dd, Vec dy, Vec dz);
  // Fixed variables alone need no refinement: their rows are unit vectors, and their
  // multipliers agree with the sparse backend's to 1e-9 without it (tests/sqp).
  bool has_path_equalities_ = false;
  Eigen::VectorXd sigma_variables_, sigma_rows_, ref_d_, ref_rows_, ref_fixed_, ref_dd_, ref_dy_, ref_dz_, ref_mult_, ref_work_;
};

}  // namespace springbok::solver
