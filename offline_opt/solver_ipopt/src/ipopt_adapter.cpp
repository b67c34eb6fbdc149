#include "springbok/solver_ipopt/ipopt_adapter.hpp"

#include <algorithm>

#include <IpIpoptApplication.hpp>
#include <IpSolveStatistics.hpp>
#include <IpTNLP.hpp>
#include <vector>

namespace springbok::solver {

namespace {

using Ipopt::Index;
using Ipopt::Number;

class NlpAsTnlp final : public Ipopt::TNLP {
 public:
  NlpAsTnlp(Nlp& nlp, const IpoptOptions& options, IpoptResult& result)
      : nlp_(nlp), options_(options), result_(result), n_(nlp.num_variables()), m_(nlp.num_constraints()) {
    nlp.jacobian_structure(jac_rows_, jac_cols_);
    nlp.hessian_structure(hess_rows_, hess_cols_);
  }
  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac, Index& nnz_hess, IndexStyleEnum& style) override {
    n = n_;
    m = m_;
    nnz_jac = static_cast<Index>(jac_rows_.size());
    nnz_hess = static_cast<Index>(hess_rows_.size());
    style = C_STYLE;
    return true;
  }
  bool get_bounds_info(Index n, Number* x_l, Number* x_u, Index m, Number* g_l, Number* g_u) override {
    Eigen::Map<Eigen::VectorXd> xl(x_l, n), xu(x_u, n), gl(g_l, m), gu(g_u, m);
    Eigen::VectorXd a(n), b(n), c(m), d(m);
    nlp_.bounds(a, b, c, d);
    xl = a;
    xu = b;
    gl = c;
    gu = d;
    return true;
  }
  bool get_starting_point(Index n, bool init_x, Number* x, bool init_z, Number* z_L, Number* z_U, Index m,
                          bool init_lambda, Number* lambda) override {
    if (init_x) {
      Eigen::VectorXd x0(n);
      nlp_.initial_point(x0);
      Eigen::Map<Eigen::VectorXd>(x, n) = x0;
    }
    // Ipopt asks for multipliers only when warm_start_init_point is set (both given).
    if (init_z) {
      if (!options_.warm_bound_multipliers) return false;
      const Eigen::VectorXd& z = *options_.warm_bound_multipliers;
      for (Index i = 0; i < n; ++i) z_L[i] = std::max(0.0, -z[i]), z_U[i] = std::max(0.0, z[i]);
    }
    if (init_lambda) {
      if (!options_.warm_lambda) return false;
      Eigen::Map<Eigen::VectorXd>(lambda, m) = *options_.warm_lambda;
    }
    return true;
  }
  bool eval_f(Index n, const Number* x, bool, Number& f) override { return nlp_.objective(Eigen::Map<const Eigen::VectorXd>(x, n), f); }
  bool eval_grad_f(Index n, const Number* x, bool, Number* grad) override {
    Eigen::Map<Eigen::VectorXd> g(grad, n);
    return nlp_.gradient(Eigen::Map<const Eigen::VectorXd>(x, n), g);
  }
  bool eval_g(Index n, const Number* x, bool, Index m, Number* g) override {
    Eigen::Map<Eigen::VectorXd> gm(g, m);
    return nlp_.constraints(Eigen::Map<const Eigen::VectorXd>(x, n), gm);
  }
  bool eval_jac_g(Index n, const Number* x, bool, Index, Index nele, Index* rows, Index* cols, Number* values) override {
    if (values == nullptr) {
      for (Index k = 0; k < nele; ++k) rows[k] = jac_rows_[k], cols[k] = jac_cols_[k];
      return true;
    }
    Eigen::Map<Eigen::VectorXd> v(values, nele);
    return nlp_.jacobian(Eigen::Map<const Eigen::VectorXd>(x, n), v);
  }
  bool eval_h(Index n, const Number* x, bool, Number obj_factor, Index m, const Number* lambda, bool, Index nele, Index* rows,
              Index* cols, Number* values) override {
    if (values == nullptr) {
      for (Index k = 0; k < nele; ++k) rows[k] = hess_rows_[k], cols[k] = hess_cols_[k];
      return true;
    }
    Eigen::Map<Eigen::VectorXd> v(values, nele);
    return nlp_.hessian(Eigen::Map<const Eigen::VectorXd>(x, n), obj_factor, Eigen::Map<const Eigen::VectorXd>(lambda, m), v);
  }
  void finalize_solution(Ipopt::SolverReturn, Index n, const Number* x, const Number* z_L, const Number* z_U, Index m, const Number*,
                         const Number* lambda, Number obj_value, const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    result_.x = Eigen::Map<const Eigen::VectorXd>(x, n);
    result_.z = Eigen::Map<const Eigen::VectorXd>(z_U, n) - Eigen::Map<const Eigen::VectorXd>(z_L, n);
    result_.lambda = Eigen::Map<const Eigen::VectorXd>(lambda, m);
    result_.objective = obj_value;
  }

 private:
  Nlp& nlp_;
  const IpoptOptions& options_;
  IpoptResult& result_;
  int n_, m_;
  std::vector<int> jac_rows_, jac_cols_, hess_rows_, hess_cols_;
};

}  // namespace

IpoptResult solve_with_ipopt(Nlp& nlp, const IpoptOptions& options) {
  IpoptResult result;
  const std::string error = validate_nlp(nlp);
  if (!error.empty()) {
    result.status_code = static_cast<int>(Ipopt::Invalid_Problem_Definition);
    result.message = error;
    return result;
  }
  Ipopt::SmartPtr<Ipopt::TNLP> tnlp = new NlpAsTnlp(nlp, options, result);
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
  auto& o = *app->Options();
  o.SetNumericValue("tol", options.tolerance);
  // Ipopt's tol bounds its scaled KKT error; the unscaled constraint violation has its
  // own test, constr_viol_tol, 1e-4 by default: a solution met the rows only to that
  // (the take-off family's apex_0p35 ended at 1.03e-6 with tol 1e-6). The same
  // tolerance for both, never looser than Ipopt's default.
  o.SetNumericValue("constr_viol_tol", std::min(options.tolerance, 1e-4));
  o.SetIntegerValue("max_iter", options.max_iterations);
  // MUMPS' fill-reducing ordering fixed to AMD: its automatic choice (Ipopt's default 7)
  // picked, on the 1 ms take-off problems, an ordering that differs from run to run, and
  // with it the last digits of the solution (apex_0p25's refined table differed in 3 of
  // 3 regenerations; with AMD, three runs - one with MALLOC_PERTURB_ - gave the same bytes).
  o.SetIntegerValue("mumps_pivot_order", 0);
  o.SetIntegerValue("print_level", options.print_level);
  o.SetStringValue("sb", "yes");
  o.SetStringValue("hessian_approximation", "exact");
  if (options.warm_lambda && options.warm_bound_multipliers) {
    // Near the solution: start the barrier small and keep the given point and
    // multipliers where they are (the default pushes of 1e-2 would move the active
    // bounds' variables and multipliers far from the optimum they came from).
    o.SetStringValue("warm_start_init_point", "yes");
    o.SetNumericValue("mu_init", options.warm_mu_init);
    const double push = 1e-9;
    o.SetNumericValue("warm_start_bound_push", push);
    o.SetNumericValue("warm_start_bound_frac", push);
    o.SetNumericValue("warm_start_slack_bound_push", push);
    o.SetNumericValue("warm_start_slack_bound_frac", push);
    o.SetNumericValue("warm_start_mult_bound_push", push);
  }
  if (app->Initialize() != Ipopt::Solve_Succeeded) {
    result.message = "Ipopt failed to initialise";
    return result;
  }
  const Ipopt::ApplicationReturnStatus status = app->OptimizeTNLP(tnlp);
  result.status_code = static_cast<int>(status);
  result.converged = status == Ipopt::Solve_Succeeded;
  result.acceptable = status == Ipopt::Solved_To_Acceptable_Level;
  if (Ipopt::SmartPtr<Ipopt::SolveStatistics> stats = app->Statistics(); Ipopt::IsValid(stats))
    result.iterations = stats->IterationCount();
  if (result.converged)
    result.message = "Ipopt: optimal solution found";
  else if (status == Ipopt::Infeasible_Problem_Detected)
    result.message = "infeasible (Ipopt: converged to a point of local infeasibility)";
  else
    result.message = "Ipopt: return status " + std::to_string(result.status_code);
  return result;
}

}  // namespace springbok::solver
