#pragma once
// Sequential quadratic programming with the exact Hessian of the Lagrangian:
// inertia correction (delta I until H is positive definite on the null space of the
// equality constraints), filter line search with second-order correction
// (Waechter & Biegler 2006, applied to SQP steps) and a watchdog that takes a
// rejected full step tentatively (Chamberlain et al. 1982), a feasibility restoration phase
// (an elastic l1 NLP solved by the same SQP), and Ipopt's scaled KKT termination.
// The QP subproblems are solved by InteriorPointQp with a sparse-LDL' backend for
// general NLPs or a Riccati backend for OCPs. Set-up allocates; solve() does not
// (the restoration phase, if ever needed, allocates its own solver once).
#include <array>
#include <utility>
#include <functional>
#include <iosfwd>
#include <memory>
#include <string>
#include <vector>

#include "springbok/solver/nlp.hpp"
#include "springbok/solver/ocp.hpp"
#include "springbok/solver/qp.hpp"

namespace springbok::solver {

enum class SqpStatus { converged, acceptable, infeasible, iteration_limit, numerical_failure, invalid_problem };
const char* to_string(SqpStatus s);

struct SqpOptions {
  double tolerance = 1e-6;             ///< scaled KKT error (Ipopt's tol)
  double acceptable_tolerance = 1e-4;  ///< "acceptable" when met this many iterations in a row
  int acceptable_iterations = 10;
  double constraint_violation_tolerance = 1e-4;  ///< unscaled, also required for converged
  int max_iterations = 200;
  bool restoration = true;
  /// Watchdog: a full step rejected after `watchdog_trigger` cut steps in a row, from a
  /// QP solved without regularisation, is taken tentatively; so are up to
  /// `watchdog_iterations` - 1 further rejected full steps. The first full step acceptable
  /// against the stored iterate ends it; otherwise the solver returns to the stored
  /// iterate and backtracks along its step. Tentative iterations count. 0: no watchdog.
  int watchdog_iterations = 1;
  int watchdog_trigger = 1;
  std::ostream* log = nullptr;  ///< one line per iteration when set
  QpOptions qp;
};

struct SqpResult {
  SqpStatus status = SqpStatus::invalid_problem;
  std::string message;  ///< capacity reserved at set-up: filling it does not allocate
  int iterations = 0;
  int qp_iterations = 0;
  int watchdog_starts = 0;   ///< rejected full steps taken tentatively
  int watchdog_returns = 0;  ///< watchdogs that returned to their stored iterate
  double objective = 0.0;
  double kkt_error = 0.0;            ///< scaled, as Ipopt's overall NLP error
  double constraint_violation = 0.0;  ///< max norm
  Eigen::VectorXd x, lambda, z;       ///< primal, constraint and bound multipliers (Ipopt's signs, z = z_U - z_L)
};

/// What the SQP needs from a problem: values, derivatives and a QP backend.
class SqpModel {
 public:
  virtual ~SqpModel() = default;
  virtual const std::string& validation_error() const = 0;
  virtual int num_variables() const = 0;
  virtual int num_constraints() const = 0;
  virtual void bounds(Vec x_lo, Vec x_hi, Vec g_lo, Vec g_hi) const = 0;
  virtual void initial_point(Vec x) const = 0;
  virtual bool evaluate_values(ConstVec x, double& f, Vec g) = 0;
  /// Gradient into `gradient`; Jacobian and Lagrangian Hessian into the backend.
  virtual bool evaluate_derivatives(ConstVec x, ConstVec lambda, Vec gradient) = 0;
  virtual QpKktSystem& kkt() = 0;
  virtual Nlp& as_nlp() = 0;  ///< for the restoration phase
};

/// A general Nlp with the sparse LDL' backend.
class GeneralModel final : public SqpModel {
 public:
  explicit GeneralModel(Nlp& nlp);
  const std::string& validation_error() const override { return error_; }
  int num_variables() const override { return n_; }
  int num_constraints() const override { return m_; }
  void bounds(Vec x_lo, Vec x_hi, Vec g_lo, Vec g_hi) const override { nlp_.bounds(x_lo, x_hi, g_lo, g_hi); }
  void initial_point(Vec x) const override { nlp_.initial_point(x); }
  bool evaluate_values(ConstVec x, double& f, Vec g) override;
  bool evaluate_derivatives(ConstVec x, ConstVec lambda, Vec gradient) override;
  QpKktSystem& kkt() override { return *kkt_; }
  Nlp& as_nlp() override { return nlp_; }

 private:
  Nlp& nlp_;
  int n_ = 0, m_ = 0;
  std::string error_;
  std::unique_ptr<SparseKkt> kkt_;
};

/// An OcpProblem with the Riccati backend.
class OcpModel final : public SqpModel {
 public:
  explicit OcpModel(OcpProblem& ocp);
  const std::string& validation_error() const override { return error_; }
  int num_variables() const override { return layout_.num_variables; }
  int num_constraints() const override { return layout_.num_constraints; }
  void bounds(Vec x_lo, Vec x_hi, Vec g_lo, Vec g_hi) const override { ocp_bounds(ocp_, layout_, x_lo, x_hi, g_lo, g_hi); }
  void initial_point(Vec x) const override { ocp_initial_point(ocp_, layout_, x); }
  bool evaluate_values(ConstVec x, double& f, Vec g) override;
  bool evaluate_derivatives(ConstVec x, ConstVec lambda, Vec gradient) override;
  QpKktSystem& kkt() override { return *kkt_; }
  Nlp& as_nlp() override { return nlp_; }

 private:
  OcpProblem& ocp_;
  std::string error_;
  OcpLayout layout_;
  OcpAsNlp nlp_;
  std::unique_ptr<RiccatiKkt> kkt_;
  Eigen::VectorXd cost_gradient_, dynamics_weights_;
};

struct WarmStart {
  const Eigen::VectorXd* x = nullptr;
  const Eigen::VectorXd* lambda = nullptr;
  const Eigen::VectorXd* z = nullptr;
};

class SqpSolver {
 public:
  SqpSolver(SqpModel& model, SqpOptions options = {});
  ~SqpSolver();
  /// From the model's initial point, or from `warm` (any of x, lambda, z).
  const SqpResult& solve(const WarmStart& warm = {});
  const SqpResult& result() const { return result_; }
  SqpOptions& options() { return options_; }
  /// Called after each accepted iterate; returning true stops with status converged
  /// (used by the restoration phase to hand back an acceptable point).
  std::function<bool(ConstVec x)> stop_early;

 private:
  struct FilterEntry {
    double theta, phi;
  };
  struct Reference {  ///< the point a trial step is judged against
    double theta, phi, slope;
  };
  struct Errors {
    double overall = 0.0, primal = 0.0, dual = 0.0, complementarity = 0.0;
  };
  static constexpr std::size_t kFilterCapacity = 512;
  double violation(ConstVec g) const;  ///< l1 norm of the constraint violation
  double max_violation(ConstVec g) const;
  void kkt_error(Errors& e);
  bool acceptable_to_filter(double theta, double phi) const;
  void add_to_filter(double theta, double phi);
  bool acceptable_trial(double theta_trial, double f_trial, double alpha, const Reference& ref, bool& f_type) const;
  bool second_order_correction(const Reference& ref, double& f_trial, bool& f_type);
  bool backtrack(const Reference& here, double& f_trial, double& alpha, bool& f_type);
  Reference return_to_watchdog_start();
  /// The vectors a watchdog stores at its start, each with the live one it restores.
  std::array<std::pair<Eigen::VectorXd*, Eigen::VectorXd*>, 7> watchdog_copies();
  bool regularise();
  QpStatus solve_qp(ConstVec g_linearised);
  bool restore(double theta, double phi, SqpStatus& status, const char*& message);
  void project_to_bounds(Vec x) const;
  void log_iteration(int iteration, const Errors& e, double step_norm, double alpha, char kind);
  const SqpResult& finish(SqpStatus status, const char* message, int iteration);

  SqpModel& model_;
  SqpOptions options_;
  int n_, m_;
  SqpResult result_;
  std::string setup_error_;
  Eigen::VectorXd x_lo_, x_hi_, g_lo_, g_hi_, x_, lambda_, z_, g_, grad_, d_, x_trial_, g_trial_, g_soc_, dual_residual_,
      qp_d_lo_, qp_d_hi_, qp_r_lo_, qp_r_hi_, jd_, qp_lambda_, qp_z_, curvature_w_variables_, curvature_w_rows_;
  std::vector<char> fixed_;
  std::vector<FilterEntry> filter_;
  InteriorPointQp qp_;
  double f_ = 0.0, current_error_ = 0.0, delta_last_ = 0.0, theta_max_ = 0.0, theta_min_ = 0.0;
  int qp_iterations_total_ = 0, iteration_qp_ = 0;
  bool stopped_early_ = false;
  bool warm_qp_ = false;  ///< the last QP was solved and its full step taken: warm-start the next
  // Watchdog: the iterate it started from, and its step.
  int watchdog_trial_ = 0, cut_steps_in_a_row_ = 0, watchdog_starts_ = 0, watchdog_returns_ = 0;
  Reference watchdog_ref_{};
  double watchdog_f_ = 0.0, watchdog_delta_last_ = 0.0;
  Eigen::VectorXd watchdog_x_, watchdog_g_, watchdog_lambda_, watchdog_z_, watchdog_d_, watchdog_qp_lambda_, watchdog_qp_z_;
  double restoration_theta_ = 0.0;
  Eigen::VectorXd restoration_start_;
  // Restoration phase: created on first use.
  std::unique_ptr<Nlp> restoration_nlp_;
  std::unique_ptr<GeneralModel> restoration_model_;
  std::unique_ptr<SqpSolver> restoration_solver_;
};

/// Convenience: solve an Nlp or an OCP with a fresh solver.
SqpResult solve_sqp(Nlp& nlp, const SqpOptions& options = {});
SqpResult solve_sqp(OcpProblem& ocp, const SqpOptions& options = {});

}  // namespace springbok::solver
