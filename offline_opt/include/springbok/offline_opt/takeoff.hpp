#pragma once
// The take-off trajectory optimisation (paper Sec. III-C, problem 21): the highest
// apex the drives allow, stance then flight up to the apex, in the paper's inverse-
// dynamics form. Node state x = [q, v, a, f] (11), control u = [jerk, yank] (5),
// parameters p = [dt_stance, dt_flight]; the transition integrates the jerk and the
// yank exactly over each interval, so the trajectory between nodes is the piecewise
// cubic (q) / linear (f) the re-sampling uses. The inverse dynamics at every node
// gives the joint torques and, for the unactuated guide, a residual held at zero.
#include <array>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "springbok/model/leg_model.hpp"
#include "springbok/model/leg_terms.hpp"
#include "springbok/model/strict_yaml.hpp"
#include "springbok/offline_opt/ocp_solve.hpp"
#include "springbok/offline_opt/solver.hpp"

namespace springbok::offline_opt {

/// How the table is played: joint impedance around a set-point the drive holds for a
/// command period. Over each period the held set-point makes the impedance torque a
/// sawtooth of amplitude (Kp v + Kd a) T / 2 per joint; with the foot stuck, the
/// ground takes it as a ripple of the contact force (docs/takeoff.md). The plan keeps
/// the friction cone and the normal-force margin for the force plus and minus it.
struct TrackingRipple {
  std::array<double, 2> kp_nm_per_rad{0, 0}, kd_nm_s_per_rad{0, 0};
  double command_period_s = 0;
  bool active() const { return command_period_s > 0 && (kp_nm_per_rad != std::array<double, 2>{0, 0} || kd_nm_s_per_rad != std::array<double, 2>{0, 0}); }
};

struct TakeoffSettings {
  std::string source;
  int stance_intervals = 60;
  int flight_intervals = 40;
  double dt_min_s = 0.001, dt_max_s = 0.01;
  double refined_dt_s = 0.001;
  double position_margin_rad = 0.04;
  double speed_limit_rad_per_s = 19.285;
  double min_joint_height_m = 0.02;
  double apex_min_extension = 0.9;
  double min_normal_force_n = 0;
  /// The friction cone the plan keeps (below the leg's real coefficient): the margin
  /// absorbs the horizontal force the replay's tracking adds (config/takeoff.yaml).
  double design_friction_coefficient = 0.6;
  /// The tip's x relative to the hip, held through the stance (the one stance tip x of
  /// every stance: the landing touches down there, so Recover can reach the thrust's
  /// start pose; config/takeoff.yaml `stance.tip_x_from_hip_m`).
  double stance_tip_x_from_hip_m = 0.0;
  TrackingRipple tracking;
  double w_force = 0, w_yank = 0, w_velocity = 0, w_acceleration = 0, w_jerk = 0;
  std::array<double, 2> guess_pose_rad{0.6, 1.2};
  double guess_dt_s = 0.005;
  double tolerance = 1e-6;
  int max_iterations = 300;
  /// < 0: the highest apex (problem 21). Otherwise the family of jumps: reach exactly
  /// this apex tip height [m] with the least battery energy drawn (`--apex-tip-height`).
  double target_apex_tip_height_m = -1;
  bool targets_height() const { return target_apex_tip_height_m >= 0; }
};

/// The family's objective is the battery energy drawn divided by this [J], so that it
/// is of order one like the apex height of problem 21.
inline constexpr double kTakeoffEnergyScaleJ = 100.0;

/// The coarse and the refined grids hold at most this many intervals (stance plus flight):
/// the refined problem's memory and solve time grow with it, and the shipped refined
/// problem has about 1100.
inline constexpr int kMaxTakeoffIntervals = 20000;
/// The longest coarse step [s]: the shipped ones are 10 ms at most, and a 60-interval
/// stance at 0.1 s lasts 6 s, far beyond any jump.
inline constexpr double kMaxTakeoffStepS = 0.1;

/// Every value range-checked (docs/config.md). With `leg`, also the limits that depend on
/// it (check_limits_against_leg): the tools pass the leg they solve for.
TakeoffSettings read_takeoff_settings(const model::StrictNode& root, const model::Model* leg = nullptr);
TakeoffSettings load_takeoff_settings(const std::string& path, const model::Model* leg = nullptr);

inline constexpr int kTakeoffNx = 11;  ///< [q(3), v(3), a(3), f(2)]
inline constexpr int kTakeoffNu = 5;   ///< [jerk(3), yank(2)]
inline constexpr int kTakeoffNp = 2;   ///< [dt_stance, dt_flight]

/// The solver sees scaled variables (physical = scale x solver value) so that every
/// entry is of order one: forces of hundreds of newtons, jerks of 1e4 rad/s^3 and
/// steps of milliseconds otherwise make the KKT systems badly conditioned.
inline constexpr std::array<double, kTakeoffNx + kTakeoffNu + kTakeoffNp> kTakeoffScale{
    1, 1, 1,          // q [m, rad]
    10, 10, 10,       // v
    100, 100, 100,    // a
    100, 100,         // f [N]
    1e4, 1e4, 1e4,    // jerk
    1e5, 1e5,         // yank [N/s]
    0.01, 0.01};      // dt [s]

/// The refined problem's flight step may differ from the refined step by this fraction
/// (the stance step may not: the thrust table plays it). Rounding the flight duration
/// to whole steps changes it by at most half a step, a fraction 1 / (2 x flight
/// intervals) of it (14 intervals on the CI instance: 3.6 %); the range leaves room
/// for the optimum to move the flight duration as well.
inline constexpr double kRefinedFlightStepRange = 0.1;

/// A take-off trajectory on its node grid.
struct TakeoffTrajectory {
  int stance_intervals = 0;             ///< nodes 0..stance_intervals-1 are in contact
  double dt_stance_s = 0, dt_flight_s = 0;
  std::vector<Eigen::Matrix<double, kTakeoffNx, 1>> x;  ///< nodes 0..N
  std::vector<Eigen::Matrix<double, kTakeoffNu, 1>> u;  ///< intervals 0..N-1 (u_N unused, zero)
  int intervals() const { return static_cast<int>(x.size()) - 1; }
  double time_of(int node) const;
  double step_of(int interval) const { return interval < stance_intervals ? dt_stance_s : dt_flight_s; }
  /// State at time t, integrating the interval's jerk and yank exactly.
  Eigen::Matrix<double, kTakeoffNx, 1> state_at(double t) const;
  /// Re-sampled with a stance step dt (its duration rounded to whole steps) and the
  /// flight's duration kept (its step the nearest to dt that divides it).
  TakeoffTrajectory resampled(double dt) const;
};

/// The stance's vertical ground force set, sample by sample, to what the motion
/// needs with no guide force (the base row of the inverse dynamics), and the yank to
/// match. A coarse optimum meets the guide row only at its nodes; re-sampled at 1 kHz
/// its interpolated force is off by up to ~10 N in between (the paper's Fig. 4
/// pitfall), and a drive told to follow that force plan misses the jump.
void make_stance_force_consistent(const model::Model& model, TakeoffTrajectory& t);

/// The exact transition of one interval: the jerk and yank held.
template <class S>
Eigen::Matrix<S, kTakeoffNx, 1> integrate_interval(const Eigen::Matrix<S, kTakeoffNx, 1>& x,
                                                    const Eigen::Matrix<S, kTakeoffNu, 1>& u, const S& dt) {
  Eigen::Matrix<S, kTakeoffNx, 1> n;
  const S h2 = dt * dt / S(2), h3 = dt * dt * dt / S(6);
  for (int i = 0; i < 3; ++i) {
    n[i] = x[i] + dt * x[3 + i] + h2 * x[6 + i] + h3 * u[i];
    n[3 + i] = x[3 + i] + dt * x[6 + i] + h2 * u[i];
    n[6 + i] = x[6 + i] + dt * u[i];
  }
  for (int i = 0; i < 2; ++i) n[9 + i] = x[9 + i] + dt * u[3 + i];
  return n;
}

/// Per-node quantities the constraints choose from (one function, one AD pass).
enum NodeQuantity : int {
  kGuideForce = 0,  ///< (B a + h - J^T f)[0]: what the unactuated guide would push
  kTorqueHip, kTorqueKnee,
  kCurrentHip, kCurrentKnee,
  kTipVelX, kTipVelZ,
  kTipAccX, kTipAccZ,  ///< J_tip a + Jdot_tip v: held at the first node (no zig-zag mode)
  kConePlus, kConeMinus,  ///< +-f_x - mu f_z <= 0
  /// The same for f +- the tracking ripple's contact force (TrackingRipple), and the
  /// normal force of both: what the stuck foot sees at the ends of a command period.
  kRippleConePlusHi, kRippleConeMinusHi, kRippleConePlusLo, kRippleConeMinusLo,
  kRippleNormalHi, kRippleNormalLo,
  kKneeHeight, kTipHeight,
  kComVelZ,
  kHipAboveTip,  ///< hip height minus tip height: the leg extended below the hip
  kTipXFromHip,  ///< tip x minus hip x: fixed at the first node (the tip is still in stance)
  kNumNodeQuantities
};

template <class S>
Eigen::Matrix<S, kNumNodeQuantities, 1> node_quantities(const model::Model& m, double mu,
                                                          const Eigen::Matrix<S, kTakeoffNx, 1>& x,
                                                          const TrackingRipple& ripple = {});

/// Problem 21 as an optimal-control problem for the SQP (and, through OcpAsNlp, Ipopt).
class TakeoffOcp final : public sqp::OcpProblem {
 public:
  /// `fixed_dt_s` > 0: the refined problem, its stance step fixed at `fixed_dt_s` and its
  /// flight step within kRefinedFlightStepRange of it.
  TakeoffOcp(const model::Model& model, const TakeoffSettings& settings, int stance_intervals, int flight_intervals,
             double fixed_dt_s = 0.0);
  std::string name() const override { return fixed_dt_ > 0 ? "takeoff_refined" : "takeoff_coarse"; }
  int num_stages() const override { return n_stance_ + n_flight_; }
  int num_parameters() const override { return kTakeoffNp; }
  sqp::StageDimensions dimensions(int stage) const override;
  void stage_bounds(int stage, sqp::Vec x_lo, sqp::Vec x_hi, sqp::Vec u_lo, sqp::Vec u_hi, sqp::Vec g_lo,
                    sqp::Vec g_hi) const override;
  void parameter_bounds(sqp::Vec p_lo, sqp::Vec p_hi) const override;
  void initial_guess(int stage, sqp::Vec x, sqp::Vec u) const override;
  void initial_parameters(sqp::Vec p) const override;
  bool evaluate(int stage, sqp::ConstVec x, sqp::ConstVec u, sqp::ConstVec p, double& cost, sqp::Vec next_state,
                sqp::Vec path) override;
  bool evaluate_derivatives(int stage, sqp::ConstVec x, sqp::ConstVec u, sqp::ConstVec p, sqp::Vec cost_gradient,
                            sqp::Mat dynamics_jacobian, sqp::Mat path_jacobian) override;
  bool evaluate_hessian(int stage, sqp::ConstVec x, sqp::ConstVec u, sqp::ConstVec p, double cost_weight,
                        sqp::ConstVec dynamics_weights, sqp::ConstVec path_weights, sqp::Mat hessian) override;
  bool evaluate_derivatives_and_hessian(int stage, sqp::ConstVec x, sqp::ConstVec u, sqp::ConstVec p, double cost_weight,
                                        sqp::ConstVec dynamics_weights, sqp::ConstVec path_weights, sqp::Vec cost_gradient,
                                        sqp::Mat dynamics_jacobian, sqp::Mat path_jacobian, sqp::Mat hessian) override;
  /// kFast: takeoff_derivatives.cpp's closed-form path (equal to the reference to ~1e-14
  /// relative, 50x cheaper per stage Hessian); kReference (the default): the nested-dual
  /// passes over the node quantities and the transition. The reference stays the default
  /// because the shipped coarse problem's path moves with last-bit changes of its
  /// derivatives: with the fast path our SQP converges in 70 instead of 83 iterations to
  /// another local optimum whose refined grid has 776 nodes (TakeoffPipeline asks >= 800);
  /// the CI instance solves the same by either path (tests/offline_opt/stage_derivatives_test.cpp).
  bool set_derivative_path(sqp::DerivativePath path) override {
    path_ = path;
    return true;
  }

  /// Use `guess` (same grid) as the initial point instead of the crouched pose.
  /// Kept as a copy: the problem refers to nothing of the caller's after this call.
  void set_initial_trajectory(const TakeoffTrajectory& guess) { guess_ = guess; }
  /// The node values of a flat solution vector in OcpLayout order.
  TakeoffTrajectory unpack(const Eigen::VectorXd& z) const;
  /// The inverse of unpack: `t` (on this problem's grid) as a flat scaled vector.
  Eigen::VectorXd pack(const TakeoffTrajectory& t) const;
  /// Which node quantities stage k constrains, in order.
  const std::vector<int>& constrained_quantities(int stage) const;
  int stance_intervals() const { return n_stance_; }
  double speed_limit_rad_per_s() const { return s_.speed_limit_rad_per_s; }
  double fixed_step_s() const { return fixed_dt_; }  ///< the refined (stance) step; 0 when the steps are free

 private:
  bool in_stance(int stage) const { return stage < n_stance_; }
  /// The fast path; without `hessian` (and its weights) the first derivatives only.
  bool fast_derivatives(int stage, sqp::ConstVec x, sqp::ConstVec u, sqp::ConstVec p, double cost_weight,
                        const sqp::ConstVec* dynamics_weights, const sqp::ConstVec* path_weights,
                        sqp::Vec cost_gradient, sqp::Mat dynamics_jacobian, sqp::Mat path_jacobian,
                        sqp::Mat* hessian) const;
  const model::Model& model_;
  model::LegTermsParameters terms_;
  sqp::DerivativePath path_ = sqp::DerivativePath::kReference;
  TakeoffSettings s_;
  int n_stance_, n_flight_;
  double fixed_dt_;
  std::vector<int> first_rows_, stance_rows_, liftoff_rows_, flight_rows_, final_rows_;
  Eigen::Matrix<double, kTakeoffNx, 1> guess_state_;
  std::optional<TakeoffTrajectory> guess_;
};

}  // namespace springbok::offline_opt

namespace springbok::offline_opt {

/// One solve of a take-off problem: the solver's report and the node values.
struct TakeoffSolveReport : OcpSolveReport {
  TakeoffTrajectory trajectory;
};

/// Solves `ocp` from its initial guess (or from `warm_*` when given, SQP only).
TakeoffSolveReport solve_takeoff_problem(TakeoffOcp& ocp, SolverChoice solver, const TakeoffSettings& settings,
                                         std::ostream* log, const Eigen::VectorXd* warm_lambda = nullptr,
                                         const Eigen::VectorXd* warm_bound_multipliers = nullptr);

/// The coarse solution's multipliers carried to the refined grid (same phase, same
/// fraction of it), for a primal-dual warm start; flat, in OcpLayout order.
struct TakeoffMultipliers {
  Eigen::VectorXd lambda, bound;  ///< constraint rows; variable bounds (z_U - z_L)
};
TakeoffMultipliers map_takeoff_multipliers(const TakeoffOcp& coarse, const OcpSolveReport& coarse_solution,
                                           const TakeoffOcp& refined);

/// The paper's pipeline: the coarse problem with free phase durations, re-sampled at
/// the refined step and re-solved on that grid (stance step fixed, flight step within
/// kRefinedFlightStepRange), warm-started.
struct TakeoffResult {
  TakeoffSolveReport coarse, refined;
};
/// `refine` false: `refined` is the coarse optimum re-sampled at the refined step,
/// not re-solved (converged false, status says so).
/// `solver` solves the coarse problem (its acceptable level suffices), `refine_solver`
/// the refined one.
TakeoffResult solve_takeoff(const model::Model& model, const TakeoffSettings& settings, SolverChoice solver,
                            SolverChoice refine_solver, std::ostream* log, bool refine = true);

}  // namespace springbok::offline_opt
