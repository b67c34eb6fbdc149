#include <algorithm>
#include <chrono>
#include <cmath>
#include <ostream>

#include "springbok/offline_opt/takeoff.hpp"

namespace springbok::offline_opt {

namespace {

// The coarse stage whose multipliers a refined stage inherits: the same phase and
// the same fraction of that phase's duration (the re-sampling stretches each phase).
int coarse_stage_of(int i, const TakeoffOcp& fine, const TakeoffOcp& coarse) {
  const int nf = fine.num_stages(), nc = coarse.num_stages();
  const int fs = fine.stance_intervals(), cs = coarse.stance_intervals();
  if (i == 0) return 0;
  if (i == nf) return nc;
  if (i == fs) return cs;  // lift-off: its own rows
  if (i < fs) return std::clamp(static_cast<int>(std::lround(double(i) / fs * cs)), 1, cs - 1);
  return std::clamp(cs + static_cast<int>(std::lround(double(i - fs) / (nf - fs) * (nc - cs))), cs + 1, nc - 1);
}

// Path rows that hold at one instant, not along a phase: their multipliers do not
// scale with the step.
bool point_row(int quantity) {
  return quantity == kTipHeight || quantity == kComVelZ || quantity == kHipAboveTip || quantity == kTipXFromHip;
}

}  // namespace

TakeoffSolveReport solve_takeoff_problem(TakeoffOcp& ocp, SolverChoice solver, const TakeoffSettings& settings,
                                         std::ostream* log, const Eigen::VectorXd* warm_lambda,
                                         const Eigen::VectorXd* warm_bound_multipliers) {
  TakeoffSolveReport r;
  OcpSolveOptions options;
  options.tolerance = settings.tolerance;
  options.max_iterations = settings.max_iterations;
  // Our SQP on its Riccati backend (solve_ocp's default): path equalities and fixed
  // variables exact in the stage elimination; it converges on this problem where the
  // sparse backend stalls (docs/sqp.md).
  options.log = log;
  options.warm_lambda = warm_lambda;
  options.warm_bound_multipliers = warm_bound_multipliers;
  static_cast<OcpSolveReport&>(r) = solve_ocp(ocp, solver, options);
  if (r.z.size() > 0) r.trajectory = ocp.unpack(r.z);
  return r;
}

TakeoffMultipliers map_takeoff_multipliers(const TakeoffOcp& coarse, const OcpSolveReport& solved, const TakeoffOcp& fine) {
  const sqp::OcpLayout lc(coarse), lf(fine);
  TakeoffMultipliers out;
  out.lambda = Eigen::VectorXd::Zero(lf.num_constraints);
  out.bound = Eigen::VectorXd::Zero(lf.num_variables);
  // The fine steps are the refined problem's start: the stance step fixed, the flight step
  // the re-sampled flight's (free within +-10 % of the stance step).
  Eigen::Matrix<double, kTakeoffNp, 1> fine_steps;
  fine.initial_parameters(fine_steps);
  const double ratio_stance = fine_steps[0] / solved.z[lc.p_offset];
  const double ratio_flight = fine_steps[1] / solved.z[lc.p_offset + 1];
  for (int i = 0; i <= fine.num_stages(); ++i) {
    const int k = coarse_stage_of(i, fine, coarse);
    const auto& sc = lc.stages[k];
    const auto& sf = lf.stages[i];
    // Multipliers of constraints along a phase are densities times the step; those
    // of the start and the apex, and the costates (dynamics rows), are not.
    const bool running = i > 0 && i < fine.num_stages();
    const double r = i < fine.stance_intervals() ? ratio_stance : ratio_flight;
    const auto& rows = fine.constrained_quantities(i);
    for (int j = 0; j < sf.ng; ++j)
      out.lambda[sf.g_offset + j] = solved.lambda[sc.g_offset + j] * (point_row(rows[j]) || i == fine.num_stages() ? 1.0 : r);
    for (int j = 0; j < sf.nx_next; ++j) out.lambda[sf.d_offset + j] = solved.lambda[sc.d_offset + j];
    for (int j = 0; j < sf.nx; ++j)
      out.bound[sf.x_offset + j] = solved.bound_multipliers[sc.x_offset + j] * (running ? r : 1.0);
  }
  return out;
}

TakeoffResult solve_takeoff(const model::Model& model, const TakeoffSettings& settings, SolverChoice solver,
                            SolverChoice refine_solver, std::ostream* log, bool refine) {
  TakeoffResult result;
  TakeoffOcp coarse(model, settings, settings.stance_intervals, settings.flight_intervals);
  if (log) *log << "take-off: coarse problem, " << coarse.num_stages() << " intervals, free phase durations\n";
  result.coarse = solve_takeoff_problem(coarse, solver, settings, log);
  // The coarse optimum only seeds the refined solve: the solver's acceptable level will do.
  if (!result.coarse.acceptable) return result;

  TakeoffTrajectory guess = result.coarse.trajectory.resampled(settings.refined_dt_s);
  make_stance_force_consistent(model, guess);
  TakeoffOcp refined(model, settings, guess.stance_intervals, guess.intervals() - guess.stance_intervals,
                     settings.refined_dt_s);
  refined.set_initial_trajectory(guess);
  if (!refine) {
    result.refined.status = "not re-solved: the coarse optimum re-sampled at the refined step";
    result.refined.z = refined.pack(guess);
    result.refined.trajectory = guess;
    return result;
  }
  if (log)
    *log << "take-off: refined problem, " << refined.num_stages() << " intervals of " << settings.refined_dt_s * 1e3
         << " ms (" << guess.stance_intervals << " in stance), warm-started (primal and dual)\n";
  const TakeoffMultipliers warm = map_takeoff_multipliers(coarse, result.coarse, refined);
  result.refined = solve_takeoff_problem(refined, refine_solver, settings, log, &warm.lambda, &warm.bound);
  return result;
}

}  // namespace springbok::offline_opt
