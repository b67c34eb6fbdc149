#pragma once
// Optimal-control problems with stages k = 0..N, each with state x_k, control u_k
// (nu_N may be 0) and path constraints g_lo <= g_k(x_k, u_k, p) <= g_hi, global
// parameters p (e.g. free phase durations), dynamics x_{k+1} = F_k(x_k, u_k, p) for
// k < N and cost sum_k l_k(x_k, u_k, p). Dimensions may differ between stages.
// Stage functions work on w = (x_k, u_k, p) and supply dense values, Jacobians and
// Hessians (typically from springbok::model::ad). The SQP keeps this structure and
// solves its QPs by a Riccati recursion; OcpAsNlp presents the same problem as a
// general Nlp (for Ipopt and the general sparse path) with the identical layout:
//   variables   [x_0, u_0, x_1, u_1, ..., x_N, u_N, p]
//   constraints [g_0, d_0, g_1, d_1, ..., g_N],  d_k = x_{k+1} - F_k(x_k, u_k, p).
#include <vector>

#include "springbok/solver/nlp.hpp"

namespace springbok::solver {

/// Where a problem's derivatives come from: its fast path (closed-form terms and adjoint
/// rules, model/fast_derivatives.hpp) or the nested-dual reference (model/autodiff.hpp),
/// kept for the tests and the benchmark. Both are exact: they differ by rounding.
enum class DerivativePath { kFast, kReference };

struct StageDimensions {
  int states = 0;
  int controls = 0;
  int path_constraints = 0;
};

class OcpProblem {
 public:
  virtual ~OcpProblem() = default;
  virtual std::string name() const { return "ocp"; }
  virtual int num_stages() const = 0;  ///< N: stages 0..N, N dynamics transitions
  virtual int num_parameters() const { return 0; }
  virtual StageDimensions dimensions(int stage) const = 0;
  virtual void stage_bounds(int stage, Vec x_lo, Vec x_hi, Vec u_lo, Vec u_hi, Vec g_lo, Vec g_hi) const = 0;
  virtual void parameter_bounds(Vec /*p_lo*/, Vec /*p_hi*/) const {}
  virtual void initial_guess(int stage, Vec x, Vec u) const = 0;
  virtual void initial_parameters(Vec /*p*/) const {}
  /// Cost l_k, next state F_k (empty at k = N) and path constraints g_k.
  virtual bool evaluate(int stage, ConstVec x, ConstVec u, ConstVec p, double& cost, Vec next_state, Vec path) = 0;
  /// d l_k / dw, d F_k / dw (nx_{k+1} x nw), d g_k / dw (ng x nw), w = (x, u, p).
  virtual bool evaluate_derivatives(int stage, ConstVec x, ConstVec u, ConstVec p, Vec cost_gradient, Mat dynamics_jacobian,
                                    Mat path_jacobian) = 0;
  /// Full symmetric nw x nw Hessian of  cost_weight l_k + dynamics_weights' F_k + path_weights' g_k.
  virtual bool evaluate_hessian(int stage, ConstVec x, ConstVec u, ConstVec p, double cost_weight, ConstVec dynamics_weights,
                                ConstVec path_weights, Mat hessian) = 0;
  /// evaluate_derivatives and evaluate_hessian at one point (what the SQP needs at each
  /// accepted iterate). A problem whose second-order pass yields the first derivatives
  /// too (springbok::model::ad::jacobian_and_weighted_hessian) overrides it to skip the
  /// first-order pass; the results must equal the two calls' bit for bit.
  virtual bool evaluate_derivatives_and_hessian(int stage, ConstVec x, ConstVec u, ConstVec p, double cost_weight,
                                                ConstVec dynamics_weights, ConstVec path_weights, Vec cost_gradient,
                                                Mat dynamics_jacobian, Mat path_jacobian, Mat hessian) {
    return evaluate_derivatives(stage, x, u, p, cost_gradient, dynamics_jacobian, path_jacobian) &&
           evaluate_hessian(stage, x, u, p, cost_weight, dynamics_weights, path_weights, hessian);
  }
  /// Selects the derivative code of every later call; false (and nothing changes) if the
  /// problem has only one.
  virtual bool set_derivative_path(DerivativePath /*path*/) { return false; }
};

/// An OCP that forwards every call to another: the base of a problem that changes a few
/// of another's answers (a pinned parameter, timed stage functions) and keeps the rest.
class ForwardingOcp : public OcpProblem {
 public:
  explicit ForwardingOcp(OcpProblem& inner) : inner_(inner) {}
  std::string name() const override { return inner_.name(); }
  int num_stages() const override { return inner_.num_stages(); }
  int num_parameters() const override { return inner_.num_parameters(); }
  StageDimensions dimensions(int stage) const override { return inner_.dimensions(stage); }
  void stage_bounds(int stage, Vec x_lo, Vec x_hi, Vec u_lo, Vec u_hi, Vec g_lo, Vec g_hi) const override {
    inner_.stage_bounds(stage, x_lo, x_hi, u_lo, u_hi, g_lo, g_hi);
  }
  void parameter_bounds(Vec p_lo, Vec p_hi) const override { inner_.parameter_bounds(p_lo, p_hi); }
  void initial_guess(int stage, Vec x, Vec u) const override { inner_.initial_guess(stage, x, u); }
  void initial_parameters(Vec p) const override { inner_.initial_parameters(p); }
  bool evaluate(int stage, ConstVec x, ConstVec u, ConstVec p, double& cost, Vec next_state, Vec path) override {
    return inner_.evaluate(stage, x, u, p, cost, next_state, path);
  }
  bool evaluate_derivatives(int stage, ConstVec x, ConstVec u, ConstVec p, Vec cost_gradient, Mat dynamics_jacobian,
                            Mat path_jacobian) override {
    return inner_.evaluate_derivatives(stage, x, u, p, cost_gradient, dynamics_jacobian, path_jacobian);
  }
  bool evaluate_hessian(int stage, ConstVec x, ConstVec u, ConstVec p, double cost_weight, ConstVec dynamics_weights,
                        ConstVec path_weights, Mat hessian) override {
    return inner_.evaluate_hessian(stage, x, u, p, cost_weight, dynamics_weights, path_weights, hessian);
  }
  bool evaluate_derivatives_and_hessian(int stage, ConstVec x, ConstVec u, ConstVec p, double cost_weight,
                                        ConstVec dynamics_weights, ConstVec path_weights, Vec cost_gradient,
                                        Mat dynamics_jacobian, Mat path_jacobian, Mat hessian) override {
    return inner_.evaluate_derivatives_and_hessian(stage, x, u, p, cost_weight, dynamics_weights, path_weights, cost_gradient,
                                                   dynamics_jacobian, path_jacobian, hessian);
  }
  bool set_derivative_path(DerivativePath path) override { return inner_.set_derivative_path(path); }

 private:
  OcpProblem& inner_;
};

/// Where each stage lives in the flat NLP vectors.
struct OcpLayout {
  struct Stage {
    int nx, nu, ng;
    int nx_next;     ///< states of stage k+1 (0 at k = N)
    int x_offset;    ///< x_k, followed by u_k
    int g_offset;    ///< g_k, followed by d_k
    int d_offset;
  };
  std::vector<Stage> stages;
  int num_parameters = 0;
  int p_offset = 0;
  int num_variables = 0;
  int num_constraints = 0;
  explicit OcpLayout(const OcpProblem& ocp);
  OcpLayout() = default;
};

/// Gathers all bounds and the initial guess of an OCP into flat vectors.
void ocp_bounds(const OcpProblem& ocp, const OcpLayout& layout, Vec x_lo, Vec x_hi, Vec g_lo, Vec g_hi);
void ocp_initial_point(const OcpProblem& ocp, const OcpLayout& layout, Vec x);
/// Empty string when the OCP's dimensions are consistent and no bound is crossed (lower above
/// upper), otherwise what is wrong.
std::string validate_ocp(const OcpProblem& ocp);

class OcpAsNlp final : public Nlp {
 public:
  explicit OcpAsNlp(OcpProblem& ocp);
  std::string name() const override { return ocp_.name(); }
  int num_variables() const override { return layout_.num_variables; }
  int num_constraints() const override { return layout_.num_constraints; }
  void bounds(Vec x_lo, Vec x_hi, Vec g_lo, Vec g_hi) const override;
  void initial_point(Vec x) const override;
  void jacobian_structure(std::vector<int>& rows, std::vector<int>& cols) const override;
  void hessian_structure(std::vector<int>& rows, std::vector<int>& cols) const override;
  bool objective(ConstVec x, double& f) override;
  bool gradient(ConstVec x, Vec grad) override;
  bool constraints(ConstVec x, Vec g) override;
  bool jacobian(ConstVec x, Vec values) override;
  bool hessian(ConstVec x, double objective_factor, ConstVec lambda, Vec values) override;
  const OcpLayout& layout() const { return layout_; }
  OcpProblem& ocp() { return ocp_; }

 private:
  // Ipopt asks for f and g, and for grad f and the Jacobian, at the same x one after
  // the other: one pass over the stages serves each pair (the stage values and first
  // derivatives are kept with the x they belong to). Both caches are dropped in
  // bounds() and initial_point(): Ipopt calls both at every solve's start, our SQP's
  // general path only bounds() when its model is built and initial_point() on a cold
  // start, so a problem changed between warm-started solves of one OcpAsNlp at the same
  // x would be served stale values (nothing does that today: each solve builds its own).
  bool evaluate_values(ConstVec x);
  bool evaluate_first_derivatives(ConstVec x);
  void drop_caches() const { values_cached_ = derivatives_cached_ = false; }

  OcpProblem& ocp_;
  OcpLayout layout_;
  std::vector<Eigen::VectorXd> next_, path_, grad_, dynamics_weights_;
  std::vector<Eigen::MatrixXd> dyn_jac_, path_jac_, hess_;
  Eigen::VectorXd values_at_, derivatives_at_;  ///< the x of the cached values / derivatives
  mutable bool values_cached_ = false, derivatives_cached_ = false;
  double objective_ = 0.0;
  bool values_ok_ = false, derivatives_ok_ = false;
};

}  // namespace springbok::solver
