#pragma once
// One way to solve any of the leg's optimal-control problems with any solver: ours (the
// SQP with inner QPs, or the interior point on the NLP) or Ipopt (the reference), with
// the same options and the same report.
#include <iosfwd>
#include <string>

#include <Eigen/Core>

#include "springbok/offline_opt/solver.hpp"

namespace springbok::offline_opt {

enum class SolverChoice { kSqp, kIpopt, kInteriorPoint };

/// Which linear algebra our solvers factorise with.
enum class SqpBackend {
  kRiccati,  ///< stage-wise; path equalities and fixed variables exact (stage elimination)
  kSparse,   ///< sparse LDL' on the whole KKT system; path equalities exact, fixed variables relaxed by 1e-8
};

struct OcpSolveOptions {
  double tolerance = 1e-6;
  int max_iterations = 300;
  SqpBackend backend = SqpBackend::kRiccati;
  std::ostream* log = nullptr;  ///< iteration log when set
  const Eigen::VectorXd* warm_lambda = nullptr;            ///< dual warm start (Ipopt: both or neither)
  const Eigen::VectorXd* warm_bound_multipliers = nullptr;
};

struct OcpSolveReport {
  bool converged = false;
  bool acceptable = false;  ///< converged, or the solver's "acceptable" level
  std::string status;
  int iterations = 0;
  double solve_time_s = 0;  ///< set-up included
  double objective = 0;
  Eigen::VectorXd z, lambda, bound_multipliers;  ///< flat solution in OcpLayout order
};

/// From the problem's initial guess.
OcpSolveReport solve_ocp(sqp::OcpProblem& ocp, SolverChoice solver, const OcpSolveOptions& options);

}  // namespace springbok::offline_opt
