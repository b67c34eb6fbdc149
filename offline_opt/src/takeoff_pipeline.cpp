#include <ostream>

#include "springbok/offline_opt/takeoff.hpp"

namespace springbok::offline_opt {

TakeoffSolveReport solve_takeoff_problem(TakeoffOcp& ocp, SolverChoice solver, const TakeoffSettings& settings,
                                         std::ostream* log, const Eigen::VectorXd* warm_lambda,
                                         const Eigen::VectorXd* warm_bound_multipliers) {
  OcpSolveOptions options;
  options.tolerance = settings.tolerance;
  options.max_iterations = settings.max_iterations;
  // The sparse LDL' backend keeps the path equalities (guide force, tip velocity in
  // stance, apex CoM velocity) exact. The Riccati backend relaxes them to 1e-8-wide
  // ranges whose barrier terms (Sigma ~1e8 at the start, 1e14..1e17 after one step
  // from this infeasible start) make its first QP fail (docs/sqp.md).
  options.backend = SqpBackend::kSparse;
  options.log = log;
  options.warm_lambda = warm_lambda;
  options.warm_bound_multipliers = warm_bound_multipliers;
  TakeoffSolveReport r;
  static_cast<OcpSolveReport&>(r) = solve_ocp(ocp, solver, options);
  if (r.z.size() > 0) r.trajectory = ocp.unpack(r.z);
  return r;
}

TakeoffResult solve_takeoff(const model::Model& model, const TakeoffSettings& settings, SolverChoice solver,
                            std::ostream* log) {
  TakeoffResult result;
  TakeoffOcp coarse(model, settings, settings.stance_intervals, settings.flight_intervals);
  if (log) *log << "take-off: coarse problem, " << coarse.num_stages() << " intervals, free phase durations\n";
  result.coarse = solve_takeoff_problem(coarse, solver, settings, log);
  if (!result.coarse.converged) return result;

  const TakeoffTrajectory guess = result.coarse.trajectory.resampled(settings.refined_dt_s);
  TakeoffOcp refined(model, settings, guess.stance_intervals, guess.intervals() - guess.stance_intervals,
                     settings.refined_dt_s);
  refined.set_initial_trajectory(guess);
  if (log)
    *log << "take-off: refined problem, " << refined.num_stages() << " intervals of " << settings.refined_dt_s * 1e3
         << " ms (" << guess.stance_intervals << " in stance)\n";
  result.refined = solve_takeoff_problem(refined, solver, settings, log);
  return result;
}

}  // namespace springbok::offline_opt
