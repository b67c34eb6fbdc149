#include "springbok/solver/sqp.hpp"

namespace springbok::solver {

GeneralModel::GeneralModel(Nlp& nlp) : nlp_(nlp), error_(validate_nlp(nlp)) {
  if (!error_.empty()) return;
  n_ = nlp.num_variables();
  m_ = nlp.num_constraints();
  std::vector<int> hr, hc, jr, jc;
  nlp.hessian_structure(hr, hc);
  nlp.jacobian_structure(jr, jc);
  Eigen::VectorXd xl(n_), xu(n_), gl(m_), gu(m_);
  nlp.bounds(xl, xu, gl, gu);
  std::vector<char> equality(m_), fixed(n_);
  for (int i = 0; i < m_; ++i) equality[i] = gl[i] == gu[i];
  for (int i = 0; i < n_; ++i) fixed[i] = xl[i] == xu[i];  // exact, as on the Riccati path
  kkt_ = std::make_unique<SparseKkt>(n_, m_, hr, hc, jr, jc, std::move(equality), std::move(fixed));
}

bool GeneralModel::evaluate_values(ConstVec x, double& f, Vec g) {
  return nlp_.objective(x, f) && std::isfinite(f) && nlp_.constraints(x, g) && g.allFinite();
}

bool GeneralModel::evaluate_derivatives(ConstVec x, ConstVec lambda, Vec gradient) {
  return nlp_.gradient(x, gradient) && gradient.allFinite() && nlp_.jacobian(x, kkt_->jacobian_values()) &&
         kkt_->jacobian_values().allFinite() && nlp_.hessian(x, 1.0, lambda, kkt_->hessian_values()) &&
         kkt_->hessian_values().allFinite();
}

OcpModel::OcpModel(OcpProblem& ocp) : ocp_(ocp), error_(validate_ocp(ocp)), nlp_(ocp) {
  if (!error_.empty()) return;
  layout_ = OcpLayout(ocp);
  // Path rows with equal bounds are kept exact by the Riccati backend.
  Eigen::VectorXd xl(layout_.num_variables), xu(layout_.num_variables), gl(layout_.num_constraints), gu(layout_.num_constraints);
  ocp_bounds(ocp, layout_, xl, xu, gl, gu);
  std::vector<char> equality(layout_.num_constraints);
  for (int i = 0; i < layout_.num_constraints; ++i) equality[i] = gl[i] == gu[i];
  // So are fixed variables (x_lo == x_hi): the QPs fix their steps to 0.
  std::vector<char> fixed(layout_.num_variables);
  for (int i = 0; i < layout_.num_variables; ++i) fixed[i] = xl[i] == xu[i];
  kkt_ = std::make_unique<RiccatiKkt>(layout_, equality, fixed);
  int max_nw = 0, max_nx = 0;
  for (const auto& s : layout_.stages) {
    max_nw = std::max(max_nw, s.nx + s.nu + layout_.num_parameters);
    max_nx = std::max(max_nx, s.nx_next);
  }
  cost_gradient_.setZero(max_nw);
  dynamics_weights_.setZero(max_nx);
}

bool OcpModel::evaluate_values(ConstVec x, double& f, Vec g) {
  f = 0.0;
  const auto p = x.tail(layout_.num_parameters);
  for (std::size_t k = 0; k < layout_.stages.size(); ++k) {
    const auto& s = layout_.stages[k];
    double cost = 0.0;
    auto defect = g.segment(s.d_offset, s.nx_next);
    if (!ocp_.evaluate(static_cast<int>(k), x.segment(s.x_offset, s.nx), x.segment(s.x_offset + s.nx, s.nu), p, cost, defect,
                       g.segment(s.g_offset, s.ng)))
      return false;
    if (s.nx_next > 0) defect = x.segment(layout_.stages[k + 1].x_offset, s.nx_next) - defect;
    f += cost;
  }
  return std::isfinite(f) && g.allFinite();
}

bool OcpModel::evaluate_derivatives(ConstVec x, ConstVec lambda, Vec gradient) {
  const int np = layout_.num_parameters;
  const auto p = x.tail(np);
  gradient.setZero();
  for (std::size_t k = 0; k < layout_.stages.size(); ++k) {
    const auto& s = layout_.stages[k];
    const int stage = static_cast<int>(k), nxu = s.nx + s.nu;
    RiccatiKkt::StageData& d = kkt_->stage(stage);
    const auto xk = x.segment(s.x_offset, s.nx);
    const auto uk = x.segment(s.x_offset + s.nx, s.nu);
    auto grad = cost_gradient_.head(nxu + np);
    // The defect is x_{k+1} - F, so F is weighted by minus its multiplier.
    auto weights = dynamics_weights_.head(s.nx_next);
    weights = -lambda.segment(s.d_offset, s.nx_next);
    if (!ocp_.evaluate_derivatives_and_hessian(stage, xk, uk, p, 1.0, weights, lambda.segment(s.g_offset, s.ng), grad,
                                               d.dynamics_jacobian, d.path_jacobian, d.hessian))
      return false;
    gradient.segment(s.x_offset, nxu) += grad.head(nxu);
    gradient.tail(np) += grad.tail(np);
    if (!d.hessian.allFinite() || !d.dynamics_jacobian.allFinite() || !d.path_jacobian.allFinite()) return false;
  }
  return gradient.allFinite();
}

}  // namespace springbok::solver
