#pragma once
// A primal-dual interior point applied to the nonlinear program itself (Waechter &
// Biegler 2006, the algorithm of Ipopt; with the stage-wise Riccati recursion as its
// linear solver, the design of FATROP): each iteration factorises the barrier problem's
// KKT system once (inertia correction: the factorisation reports whether the reduced
// Hessian is positive definite, and is repeated with delta I until it is), takes the
// Newton step and globalises it by a filter line search with second-order correction
// Inequality rows get slacks, bounds and slack bounds barrier terms; the
// barrier parameter follows the monotone Fiacco-McCormick rule. When the line search
// fails, an l1 restoration phase (elastic slacks on every row, the same algorithm on
// the general sparse backend) looks for a less infeasible point; "infeasible" is
// reported only when it converges at a stationary point of the violation.
// The linear algebra is any QpKktSystem (SparseKkt or RiccatiKkt, from SqpModel).
#include <Eigen/Core>
#include <functional>
#include <iosfwd>
#include <memory>
#include <string>
#include <vector>

#include "springbok/solver/sqp.hpp"

namespace springbok::solver {

namespace ip {
struct Sides;
}

/// The filter of (constraint violation theta, merit phi) pairs a trial point must not be
/// dominated by, with Waechter & Biegler's margins: an entry added for (theta, phi)
/// blocks every point with theta >= (1 - gamma_theta) theta and phi >= phi - gamma_phi theta.
class Filter {
 public:
  static constexpr double kGammaTheta = 1e-5, kGammaPhi = 1e-8;
  void reset() { entries_.clear(); }
  bool acceptable(double theta, double phi) const;
  void add(double theta, double phi);
  std::size_t size() const { return entries_.size(); }

 private:
  struct Entry {
    double theta, phi;
  };
  std::vector<Entry> entries_;
};

/// The monotone (Fiacco-McCormick) barrier rule: once the barrier problem's error is
/// below kappa_epsilon mu, mu becomes max(tolerance / 10, min(kappa_mu mu, mu^theta_mu)).
struct BarrierRule {
  double kappa_epsilon = 10.0;
  double kappa_mu = 0.2;
  double theta_mu = 1.5;
  double next(double mu, double tolerance) const;
  bool barrier_problem_solved(double barrier_error, double mu) const { return barrier_error <= kappa_epsilon * mu; }
};

struct IpOptions {
  double tolerance = 1e-6;             ///< scaled KKT error (Ipopt's tol)
  double acceptable_tolerance = 1e-4;  ///< "acceptable" when met this many iterations in a row
  int acceptable_iterations = 10;
  double constraint_violation_tolerance = 1e-4;  ///< unscaled, also required for converged
  int max_iterations = 300;
  double mu_init = 0.1;
  /// Warm start: the barrier parameter to start from and how far x is pushed inside its
  /// bounds (cold: Ipopt's 1e-2 relative).
  double warm_mu_init = 1e-6;
  double warm_bound_push = 1e-6;
  bool second_order_correction = true;
  bool restoration = true;
  BarrierRule barrier;
  std::ostream* log = nullptr;  ///< one line per iteration when set
};

struct IpResult {
  SqpStatus status = SqpStatus::invalid_problem;
  std::string message;
  int iterations = 0;
  int factorizations = 0;       ///< of the barrier KKT matrix, inertia corrections included
  int regularised_iterations = 0;  ///< iterations that needed delta > 0
  int second_order_corrections = 0;  ///< accepted second-order corrections
  int restorations = 0;
  double objective = 0.0;
  double kkt_error = 0.0;             ///< scaled, as Ipopt's overall NLP error
  double constraint_violation = 0.0;  ///< max norm, against the unrelaxed bounds
  double mu = 0.0;                    ///< the barrier parameter at the end
  Eigen::VectorXd x, lambda, z;       ///< Ipopt's signs, z = z_U - z_L
};

class InteriorPointSolver {
 public:
  InteriorPointSolver(SqpModel& model, IpOptions options = {});
  ~InteriorPointSolver();
  /// From the model's initial point, or from `warm` (x; lambda and z both or neither,
  /// as a neighbouring solution's: then the barrier starts at warm_mu_init).
  const IpResult& solve(const WarmStart& warm = {});
  const IpResult& result() const { return result_; }
  IpOptions& options() { return options_; }
  /// Called after each accepted iterate; true stops with status converged (the
  /// restoration phase hands back a point the outer problem accepts).
  std::function<bool(ConstVec x)> stop_early;

 private:
  struct Trial {
    double theta = 0.0, phi = 0.0, f = 0.0;
  };
  void initialise(const WarmStart& warm);
  bool evaluate_derivatives();
  double barrier_merit(double f, ConstVec x, ConstVec s) const;
  double violation(ConstVec g, ConstVec s) const;
  void errors(double mu, double& overall, double& primal, double& dual, double& complementarity);
  bool factorise();
  void direction(bool second_order);
  double fraction_to_boundary(double tau) const;
  double multiplier_step(double tau) const;
  bool evaluate_trial(double alpha, Trial& t);
  bool acceptable(const Trial& t, double alpha, bool& f_type) const;
  bool line_search(double& alpha, bool& f_type, char& kind);
  void accept(double alpha, double alpha_z);
  bool restore(SqpStatus& status, const char*& message);
  void log_iteration(int iteration, double primal, double dual, double alpha, char kind);
  const IpResult& finish(SqpStatus status, const char* message, int iteration);

  SqpModel& model_;
  IpOptions options_;
  int n_ = 0, m_ = 0;
  std::string setup_error_;
  IpResult result_;
  std::unique_ptr<ip::Sides> xs_, ss_;  // variable bounds, slack bounds of the inequality rows
  std::vector<char> equality_, fixed_;
  Eigen::VectorXd x_lo_, x_hi_, g_lo_, g_hi_;  // as the model states them
  Eigen::VectorXd x_, s_, y_, zf_, g_, grad_, jty_, dx_, ds_, dy_, dzf_, x_trial_, s_trial_, g_trial_, c_, c_soc_;
  Eigen::VectorXd sigma_x_, sigma_s_, rx_, rs_, q_, rhs_d_, rhs_e_, rhs_f_, jdx_;
  Eigen::VectorXd dx_keep_, ds_keep_, dy_keep_, dzf_keep_;  // the uncorrected step while a correction is tried
  Filter filter_;
  double f_ = 0.0, f_trial_ = 0.0, mu_ = 0.1, delta_last_ = 0.0, theta_max_ = 0.0, theta_min_ = 0.0, slope_ = 0.0, theta_ = 0.0, phi_ = 0.0;
  bool regularised_ = false;
  int factorizations_ = 0;
  // Restoration phase: created on first use.
  std::unique_ptr<Nlp> restoration_nlp_;
  std::unique_ptr<GeneralModel> restoration_model_;
  std::unique_ptr<InteriorPointSolver> restoration_solver_;
  Eigen::VectorXd restoration_start_;
  double restoration_theta_ = 0.0;
  bool stopped_early_ = false;
};

}  // namespace springbok::solver
