#include "springbok/offline_opt/ocp_solve.hpp"

#include <chrono>
#include <memory>

#include "springbok/solver_ipopt/ipopt_adapter.hpp"
#include "springbok/solver/interior_point.hpp"
#include "springbok/solver/sqp.hpp"

namespace springbok::offline_opt {

OcpSolveReport solve_ocp(sqp::OcpProblem& ocp, SolverChoice solver, const OcpSolveOptions& options) {
  OcpSolveReport r;
  const auto start = std::chrono::steady_clock::now();
  sqp::OcpAsNlp nlp(ocp);
  if (solver == SolverChoice::kIpopt) {
    sqp::IpoptOptions o;
    o.tolerance = options.tolerance;
    o.max_iterations = options.max_iterations;
    o.print_level = options.log ? 5 : 0;
    o.warm_lambda = options.warm_lambda;
    o.warm_bound_multipliers = options.warm_bound_multipliers;
    const sqp::IpoptResult res = sqp::solve_with_ipopt(nlp, o);
    r.converged = res.converged;
    r.acceptable = res.converged || res.acceptable;
    r.status = res.message;
    r.iterations = res.iterations;
    r.objective = res.objective;
    r.z = res.x;
    r.lambda = res.lambda;
    r.bound_multipliers = res.z;
  } else if (solver == SolverChoice::kInteriorPoint) {
    std::unique_ptr<sqp::SqpModel> model;
    if (options.backend == SqpBackend::kSparse)
      model = std::make_unique<sqp::GeneralModel>(nlp);
    else
      model = std::make_unique<sqp::OcpModel>(ocp);
    sqp::IpOptions o;
    o.tolerance = options.tolerance;
    o.max_iterations = options.max_iterations;
    o.log = options.log;
    sqp::InteriorPointSolver ip_solver(*model, o);
    Eigen::VectorXd x0(model->num_variables());
    model->initial_point(x0);
    sqp::WarmStart warm;
    warm.x = &x0;
    warm.lambda = options.warm_lambda;
    warm.z = options.warm_bound_multipliers;
    const sqp::IpResult& res = ip_solver.solve(warm);
    r.converged = res.status == sqp::SqpStatus::converged;
    r.acceptable = r.converged || res.status == sqp::SqpStatus::acceptable;
    r.status = std::string(sqp::to_string(res.status)) + (res.message.empty() ? "" : ": " + res.message);
    r.iterations = res.iterations;
    r.objective = res.objective;
    r.z = res.x;
    r.lambda = res.lambda;
    r.bound_multipliers = res.z;
  } else {
    std::unique_ptr<sqp::SqpModel> model;
    if (options.backend == SqpBackend::kSparse)
      model = std::make_unique<sqp::GeneralModel>(nlp);
    else
      model = std::make_unique<sqp::OcpModel>(ocp);
    sqp::SqpOptions o;
    o.tolerance = options.tolerance;
    o.max_iterations = options.max_iterations;
    o.log = options.log;
    sqp::SqpSolver sqp_solver(*model, o);
    Eigen::VectorXd x0(model->num_variables());
    model->initial_point(x0);
    sqp::WarmStart warm;
    warm.x = &x0;
    warm.lambda = options.warm_lambda;
    warm.z = options.warm_bound_multipliers;
    const sqp::SqpResult& res = sqp_solver.solve(warm);
    r.converged = res.status == sqp::SqpStatus::converged;
    r.acceptable = r.converged || res.status == sqp::SqpStatus::acceptable;
    r.status = std::string(sqp::to_string(res.status)) + (res.message.empty() ? "" : ": " + res.message);
    r.iterations = res.iterations;
    r.objective = res.objective;
    r.z = res.x;
    r.lambda = res.lambda;
    r.bound_multipliers = res.z;
  }
  r.solve_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return r;
}

}  // namespace springbok::offline_opt
