#pragma once
// Ipopt on the take-off problems with what the refined re-solve needs and the shared
// adapter (sqp/ipopt_adapter, owned by the SQP work) does not offer yet: a primal-dual
// warm start (constraint and bound multipliers) and a small initial barrier parameter.
// To be folded into sqp::solve_with_ipopt once that accepts a warm start.
#include <Eigen/Core>

#include "springbok/offline_opt/sqp/ipopt_adapter.hpp"
#include "springbok/offline_opt/sqp/nlp.hpp"

namespace springbok::offline_opt {

struct IpoptWarmStart {
  const Eigen::VectorXd* lambda = nullptr;  ///< constraint multipliers (Ipopt's sign)
  const Eigen::VectorXd* z = nullptr;       ///< bound multipliers z_U - z_L
  double mu_init = 1e-6;                    ///< the barrier parameter near the solution
};

struct TakeoffIpoptOptions {
  double tolerance = 1e-6;
  int max_iterations = 3000;
  int print_level = 0;
  bool adaptive_mu = false;             ///< Ipopt's mu_strategy adaptive instead of monotone
  const IpoptWarmStart* warm = nullptr;  ///< primal from nlp.initial_point(), duals from here
};

sqp::IpoptResult solve_takeoff_with_ipopt(sqp::Nlp& nlp, const TakeoffIpoptOptions& options);

}  // namespace springbok::offline_opt
