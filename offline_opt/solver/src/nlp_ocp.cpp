#include <sstream>
#include <string>

#include "springbok/solver/ocp.hpp"

namespace springbok::solver {

std::string validate_nlp(const Nlp& nlp) {
  std::ostringstream err;
  const int n = nlp.num_variables(), m = nlp.num_constraints();
  if (n <= 0 || m < 0) {
    err << nlp.name() << ": " << n << " variables and " << m << " constraints (expected n > 0, m >= 0)";
    return err.str();
  }
  std::vector<int> rows, cols;
  nlp.jacobian_structure(rows, cols);
  if (rows.size() != cols.size()) {
    err << nlp.name() << ": Jacobian pattern has " << rows.size() << " rows but " << cols.size() << " columns";
    return err.str();
  }
  for (std::size_t k = 0; k < rows.size(); ++k)
    if (rows[k] < 0 || rows[k] >= m || cols[k] < 0 || cols[k] >= n) {
      err << nlp.name() << ": Jacobian entry " << k << " at (" << rows[k] << ", " << cols[k] << ") outside " << m << " x " << n;
      return err.str();
    }
  nlp.hessian_structure(rows, cols);
  if (rows.size() != cols.size()) {
    err << nlp.name() << ": Hessian pattern has " << rows.size() << " rows but " << cols.size() << " columns";
    return err.str();
  }
  for (std::size_t k = 0; k < rows.size(); ++k)
    if (rows[k] < 0 || rows[k] >= n || cols[k] < 0 || cols[k] > rows[k]) {
      err << nlp.name() << ": Hessian entry " << k << " at (" << rows[k] << ", " << cols[k]
          << ") is not in the lower triangle of " << n << " x " << n;
      return err.str();
    }
  Eigen::VectorXd xl(n), xu(n), gl(m), gu(m);
  nlp.bounds(xl, xu, gl, gu);
  for (int i = 0; i < n; ++i)
    if (!(xl[i] <= xu[i])) {
      err << nlp.name() << ": variable " << i << " has lower bound " << xl[i] << " above upper bound " << xu[i];
      return err.str();
    }
  for (int i = 0; i < m; ++i)
    if (!(gl[i] <= gu[i])) {
      err << nlp.name() << ": constraint " << i << " has lower bound " << gl[i] << " above upper bound " << gu[i];
      return err.str();
    }
  return {};
}

OcpLayout::OcpLayout(const OcpProblem& ocp) {
  const int N = ocp.num_stages();
  num_parameters = ocp.num_parameters();
  int var = 0, con = 0;
  for (int k = 0; k <= N; ++k) {
    const StageDimensions d = ocp.dimensions(k);
    Stage s{d.states, d.controls, d.path_constraints, k < N ? ocp.dimensions(k + 1).states : 0, var, con, 0};
    s.d_offset = con + s.ng;
    var += s.nx + s.nu;
    con += s.ng + s.nx_next;
    stages.push_back(s);
  }
  p_offset = var;
  num_variables = var + num_parameters;
  num_constraints = con;
}

namespace {
std::string dimensions_error(const OcpProblem& ocp) {
  std::ostringstream err;
  if (ocp.num_stages() < 1) {
    err << ocp.name() << ": " << ocp.num_stages() << " stages (expected >= 1)";
    return err.str();
  }
  if (ocp.num_parameters() < 0) {
    err << ocp.name() << ": negative number of parameters";
    return err.str();
  }
  for (int k = 0; k <= ocp.num_stages(); ++k) {
    const StageDimensions d = ocp.dimensions(k);
    if (d.states < 0 || d.controls < 0 || d.path_constraints < 0 || d.states + d.controls == 0) {
      err << ocp.name() << ": stage " << k << " has dimensions (states " << d.states << ", controls " << d.controls
          << ", path constraints " << d.path_constraints << ")";
      return err.str();
    }
  }
  return {};
}
}  // namespace

std::string validate_ocp(const OcpProblem& ocp) {
  if (std::string error = dimensions_error(ocp); !error.empty()) return error;
  std::ostringstream err;
  // Crossed bounds make every QP infeasible and the restoration problem (the same
  // bounds) invalid: refused here, before any work, naming the stage and the entry.
  const OcpLayout layout(ocp);
  Eigen::VectorXd x_lo(layout.num_variables), x_hi(layout.num_variables), g_lo(layout.num_constraints),
      g_hi(layout.num_constraints);
  ocp_bounds(ocp, layout, x_lo, x_hi, g_lo, g_hi);
  auto crossed = [&](const std::string& entry, double lo, double hi) {
    err << ocp.name() << ": " << entry << " has lower bound " << lo << " above upper bound " << hi;
    return err.str();
  };
  for (std::size_t k = 0; k < layout.stages.size(); ++k) {
    const auto& s = layout.stages[k];
    const std::string stage = "stage " + std::to_string(k) + " ";
    for (int i = 0; i < s.nx + s.nu; ++i)
      if (!(x_lo[s.x_offset + i] <= x_hi[s.x_offset + i]))
        return crossed(stage + (i < s.nx ? "state " + std::to_string(i) : "control " + std::to_string(i - s.nx)),
                       x_lo[s.x_offset + i], x_hi[s.x_offset + i]);
    for (int i = 0; i < s.ng; ++i)
      if (!(g_lo[s.g_offset + i] <= g_hi[s.g_offset + i]))
        return crossed(stage + "path constraint " + std::to_string(i), g_lo[s.g_offset + i], g_hi[s.g_offset + i]);
  }
  for (int i = 0; i < layout.num_parameters; ++i)
    if (!(x_lo[layout.p_offset + i] <= x_hi[layout.p_offset + i]))
      return crossed("parameter " + std::to_string(i), x_lo[layout.p_offset + i], x_hi[layout.p_offset + i]);
  return {};
}

void ocp_bounds(const OcpProblem& ocp, const OcpLayout& L, Vec x_lo, Vec x_hi, Vec g_lo, Vec g_hi) {
  for (std::size_t k = 0; k < L.stages.size(); ++k) {
    const auto& s = L.stages[k];
    ocp.stage_bounds(static_cast<int>(k), x_lo.segment(s.x_offset, s.nx), x_hi.segment(s.x_offset, s.nx),
                     x_lo.segment(s.x_offset + s.nx, s.nu), x_hi.segment(s.x_offset + s.nx, s.nu), g_lo.segment(s.g_offset, s.ng),
                     g_hi.segment(s.g_offset, s.ng));
    g_lo.segment(s.d_offset, s.nx_next).setZero();
    g_hi.segment(s.d_offset, s.nx_next).setZero();
  }
  x_lo.tail(L.num_parameters).setConstant(-kInfinity);
  x_hi.tail(L.num_parameters).setConstant(kInfinity);
  ocp.parameter_bounds(x_lo.tail(L.num_parameters), x_hi.tail(L.num_parameters));
}

void ocp_initial_point(const OcpProblem& ocp, const OcpLayout& L, Vec x) {
  for (std::size_t k = 0; k < L.stages.size(); ++k) {
    const auto& s = L.stages[k];
    ocp.initial_guess(static_cast<int>(k), x.segment(s.x_offset, s.nx), x.segment(s.x_offset + s.nx, s.nu));
  }
  x.tail(L.num_parameters).setZero();
  ocp.initial_parameters(x.tail(L.num_parameters));
}

OcpAsNlp::OcpAsNlp(OcpProblem& ocp) : ocp_(ocp) {
  if (!dimensions_error(ocp).empty()) return;  // the model reports it; an empty layout stays harmless
  layout_ = OcpLayout(ocp);
  const int np = layout_.num_parameters;
  values_at_.resize(layout_.num_variables);
  derivatives_at_.resize(layout_.num_variables);
  for (const auto& s : layout_.stages) {
    const int nw = s.nx + s.nu + np;
    next_.emplace_back(s.nx_next);
    dynamics_weights_.emplace_back(s.nx_next);
    path_.emplace_back(s.ng);
    grad_.emplace_back(nw);
    dyn_jac_.emplace_back(s.nx_next, nw);
    path_jac_.emplace_back(s.ng, nw);
    hess_.emplace_back(nw, nw);
  }
}

void OcpAsNlp::bounds(Vec x_lo, Vec x_hi, Vec g_lo, Vec g_hi) const {
  drop_caches();
  ocp_bounds(ocp_, layout_, x_lo, x_hi, g_lo, g_hi);
}
void OcpAsNlp::initial_point(Vec x) const {
  drop_caches();
  ocp_initial_point(ocp_, layout_, x);
}

// Column of entry j of w = (x_k, u_k, p) in the flat vector.
static int w_column(const OcpLayout& L, const OcpLayout::Stage& s, int j) {
  return j < s.nx + s.nu ? s.x_offset + j : L.p_offset + (j - s.nx - s.nu);
}

void OcpAsNlp::jacobian_structure(std::vector<int>& rows, std::vector<int>& cols) const {
  rows.clear();
  cols.clear();
  const int np = layout_.num_parameters;
  for (std::size_t k = 0; k < layout_.stages.size(); ++k) {
    const auto& s = layout_.stages[k];
    const int nw = s.nx + s.nu + np;
    for (int j = 0; j < nw; ++j)
      for (int i = 0; i < s.ng; ++i) rows.push_back(s.g_offset + i), cols.push_back(w_column(layout_, s, j));
    for (int j = 0; j < nw; ++j)
      for (int i = 0; i < s.nx_next; ++i) rows.push_back(s.d_offset + i), cols.push_back(w_column(layout_, s, j));
    for (int i = 0; i < s.nx_next; ++i) rows.push_back(s.d_offset + i), cols.push_back(layout_.stages[k + 1].x_offset + i);
  }
}

void OcpAsNlp::hessian_structure(std::vector<int>& rows, std::vector<int>& cols) const {
  rows.clear();
  cols.clear();
  const int np = layout_.num_parameters;
  for (const auto& s : layout_.stages) {
    const int nxu = s.nx + s.nu;
    for (int j = 0; j < nxu; ++j)
      for (int i = j; i < nxu; ++i) rows.push_back(s.x_offset + i), cols.push_back(s.x_offset + j);
    for (int j = 0; j < nxu; ++j)
      for (int i = 0; i < np; ++i) rows.push_back(layout_.p_offset + i), cols.push_back(s.x_offset + j);
  }
  for (int j = 0; j < np; ++j)
    for (int i = j; i < np; ++i) rows.push_back(layout_.p_offset + i), cols.push_back(layout_.p_offset + j);
}

bool OcpAsNlp::evaluate_values(ConstVec x) {
  if (values_cached_ && values_at_ == x) return values_ok_;
  values_at_ = x;
  values_cached_ = true;
  values_ok_ = false;
  objective_ = 0.0;
  const auto p = x.tail(layout_.num_parameters);
  for (std::size_t k = 0; k < layout_.stages.size(); ++k) {
    const auto& s = layout_.stages[k];
    double cost = 0.0;
    if (!ocp_.evaluate(static_cast<int>(k), x.segment(s.x_offset, s.nx), x.segment(s.x_offset + s.nx, s.nu), p, cost, next_[k],
                       path_[k]))
      return false;
    objective_ += cost;
  }
  values_ok_ = true;
  return true;
}

bool OcpAsNlp::evaluate_first_derivatives(ConstVec x) {
  if (derivatives_cached_ && derivatives_at_ == x) return derivatives_ok_;
  derivatives_at_ = x;
  derivatives_cached_ = true;
  derivatives_ok_ = false;
  const auto p = x.tail(layout_.num_parameters);
  for (std::size_t k = 0; k < layout_.stages.size(); ++k) {
    const auto& s = layout_.stages[k];
    if (!ocp_.evaluate_derivatives(static_cast<int>(k), x.segment(s.x_offset, s.nx), x.segment(s.x_offset + s.nx, s.nu), p,
                                   grad_[k], dyn_jac_[k], path_jac_[k]))
      return false;
  }
  derivatives_ok_ = true;
  return true;
}

bool OcpAsNlp::objective(ConstVec x, double& f) {
  if (!evaluate_values(x)) return false;
  f = objective_;
  return std::isfinite(f);
}

bool OcpAsNlp::gradient(ConstVec x, Vec grad) {
  if (!evaluate_first_derivatives(x)) return false;
  grad.setZero();
  const int np = layout_.num_parameters;
  for (std::size_t k = 0; k < layout_.stages.size(); ++k) {
    const auto& s = layout_.stages[k];
    grad.segment(s.x_offset, s.nx + s.nu) += grad_[k].head(s.nx + s.nu);
    grad.tail(np) += grad_[k].tail(np);
  }
  return grad.allFinite();
}

bool OcpAsNlp::constraints(ConstVec x, Vec g) {
  if (!evaluate_values(x)) return false;
  for (std::size_t k = 0; k < layout_.stages.size(); ++k) {
    const auto& s = layout_.stages[k];
    g.segment(s.g_offset, s.ng) = path_[k];
    if (s.nx_next > 0) g.segment(s.d_offset, s.nx_next) = x.segment(layout_.stages[k + 1].x_offset, s.nx_next) - next_[k];
  }
  return g.allFinite();
}

bool OcpAsNlp::jacobian(ConstVec x, Vec values) {
  if (!evaluate_first_derivatives(x)) return false;
  const int np = layout_.num_parameters;
  int e = 0;
  for (std::size_t k = 0; k < layout_.stages.size(); ++k) {
    const auto& s = layout_.stages[k];
    const int nw = s.nx + s.nu + np;
    for (int j = 0; j < nw; ++j)
      for (int i = 0; i < s.ng; ++i) values[e++] = path_jac_[k](i, j);
    for (int j = 0; j < nw; ++j)
      for (int i = 0; i < s.nx_next; ++i) values[e++] = -dyn_jac_[k](i, j);
    for (int i = 0; i < s.nx_next; ++i) values[e++] = 1.0;
  }
  return values.allFinite();
}

bool OcpAsNlp::hessian(ConstVec x, double objective_factor, ConstVec lambda, Vec values) {
  const int np = layout_.num_parameters;
  const auto p = x.tail(np);
  int e = 0;
  const int pp_entries = np * (np + 1) / 2;
  const int pp_start = static_cast<int>(values.size()) - pp_entries;
  values.tail(pp_entries).setZero();
  for (std::size_t k = 0; k < layout_.stages.size(); ++k) {
    const auto& s = layout_.stages[k];
    // The defect is x_{k+1} - F, so F is weighted by minus its multiplier.
    dynamics_weights_[k] = -lambda.segment(s.d_offset, s.nx_next);
    if (!ocp_.evaluate_hessian(static_cast<int>(k), x.segment(s.x_offset, s.nx), x.segment(s.x_offset + s.nx, s.nu), p,
                               objective_factor, dynamics_weights_[k], lambda.segment(s.g_offset, s.ng), hess_[k]))
      return false;
    const int nxu = s.nx + s.nu;
    for (int j = 0; j < nxu; ++j)
      for (int i = j; i < nxu; ++i) values[e++] = hess_[k](i, j);
    for (int j = 0; j < nxu; ++j)
      for (int i = 0; i < np; ++i) values[e++] = hess_[k](nxu + i, j);
    int t = pp_start;
    for (int j = 0; j < np; ++j)
      for (int i = j; i < np; ++i) values[t++] += hess_[k](nxu + i, nxu + j);
  }
  return values.allFinite();
}

}  // namespace springbok::solver
