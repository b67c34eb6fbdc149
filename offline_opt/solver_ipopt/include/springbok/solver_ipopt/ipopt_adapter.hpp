#pragma once
// The same Nlp solved by Ipopt (MUMPS, exact Hessian): the reference of the tests and
// of sqp_bench.
#include <Eigen/Core>
#include <string>

#include "springbok/solver/nlp.hpp"

namespace springbok::solver {

struct IpoptOptions {
  double tolerance = 1e-6;
  int max_iterations = 3000;
  int print_level = 0;
  /// Primal-dual warm start (both set, or neither): the primal is nlp.initial_point(),
  /// these are the constraint multipliers (Ipopt's sign) and the bound multipliers
  /// z_U - z_L of a solution near this problem's (the take-off refinement).
  const Eigen::VectorXd* warm_lambda = nullptr;
  const Eigen::VectorXd* warm_bound_multipliers = nullptr;
  double warm_mu_init = 1e-6;  ///< the barrier parameter to start from when warm
};

struct IpoptResult {
  bool converged = false;   ///< Solve_Succeeded
  bool acceptable = false;  ///< Solved_To_Acceptable_Level
  int status_code = 0;      ///< Ipopt::ApplicationReturnStatus
  int iterations = 0;
  double objective = 0.0;
  std::string message;
  Eigen::VectorXd x, lambda, z;  ///< z = z_U - z_L
};

IpoptResult solve_with_ipopt(Nlp& nlp, const IpoptOptions& options = {});

}  // namespace springbok::solver
