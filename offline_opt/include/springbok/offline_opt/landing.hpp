#pragma once
// The landing optimisation (paper Sec. III-D-F, problem 40): the landing configuration
// q_landing and the joint impedance (Kp, Kd per joint, held from touchdown) that make
// the drives send the most energy back to the battery while the leg brakes.
//
// Transcription (docs/landing.md): multiple shooting in the closed-loop forward-
// dynamics form. Node state x = [q, v] (6), no controls, parameters
// p = [q_landing (2), Kp (2), Kd (2)]. Between nodes the stance dynamics with the tip
// held, under exactly the drive law the simulator emulates, are integrated by RK4:
//   i_q = current_for_torque(tau_imp, 0, 0),  tau_imp = Kp (q_landing - q) - Kd qdot,
//   generalised joint torque = torque_for_current(i_q, qdot, 0) = Kt i_q / eta - friction,
// with the reflected rotor inertia in B (the simulator's model). Node 0 carries the
// impact: q = q_landing, tip on the ground, v = the sticking impact map of the fall
// velocity (model::impact_sticking; it is the Coulomb map's branch whenever the
// sticking impulse lies in the friction cone, which a constraint enforces with the
// design friction coefficient). The impulse is a function of q_landing, so it is not a
// separate variable.
#include <array>
#include <cstdint>
#include <iosfwd>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "springbok/model/leg_model.hpp"
#include "springbok/model/leg_terms.hpp"
#include "springbok/model/strict_yaml.hpp"
#include "springbok/offline_opt/solver.hpp"

namespace springbok::offline_opt {

/// A landing: configuration held by the impedance from touchdown, and the gains.
struct LandingGains {
  std::array<double, 2> q_landing_rad{};
  std::array<double, 2> kp_nm_per_rad{};
  std::array<double, 2> kd_nm_s_per_rad{};
};

struct LandingStart {
  std::string name;
  LandingGains gains;
};

/// config/landing.yaml (strict).
struct LandingSettings {
  std::string source;
  int intervals = 120;
  double duration_s = 0.6;
  double design_friction_coefficient = 0.45;
  double position_margin_rad = 0.15;
  double min_joint_height_m = 0.05;
  /// Each joint's |i_q| bound: this fraction of its own drive's peak current.
  double design_current_fraction = 0.9;
  double rest_velocity_si = 0.02;
  /// +1: the knee stays bent positively (q_knee >= position margin) from touchdown to
  /// rest, -1: negatively, 0: either (limits.knee_bend: positive | negative | either).
  int knee_bend_sign = 0;
  std::array<double, 2> kp_bounds{0.0, 4000.0};
  std::array<double, 2> kd_bounds{0.0, 100.0};
  /// The foot placement (stance.tip_x_from_hip_m): node 0's tip x minus the hip's x [m],
  /// the same x every stance uses (config/takeoff.yaml's key of the same name; the
  /// pairing check trajectories::check_stance_placement). Not in landing.yaml:
  /// constrain_stance_tip_x, cleared only to measure what the placement costs.
  double stance_tip_x_from_hip_m = 0.0;
  bool constrain_stance_tip_x = true;
  double positive_part_smoothing_w = 1.0;
  double w_impact_loss = 0.2;
  double w_kp = 0.0, w_kd = 0.0;
  double w_terminal_velocity = 0.0;
  std::vector<LandingStart> starts;
  double table_v_min_mps = 0.5, table_v_max_mps = 3.5, table_v_step_mps = 0.25;
  double robustness_velocity_fraction = 0.1;
  double tolerance = 1e-6;
  int max_iterations = 500;
  LandingGains baseline;
  double dt() const { return duration_s / intervals; }
};

/// Most entries a landing table may have (table.impact_velocity_step_mps is refused
/// beyond it): each entry is one solve of a few seconds (13 entries: ~1 min), so 200 is
/// ~15 min of solving, and the firmware looks entries up by a linear scan each landing.
inline constexpr int kMaxLandingTableEntries = 200;
/// How many entries the table has: min, min + step, ... up to max (within half a step),
/// in double (a tiny step gives a huge count, not an int overflow). The load's limit
/// check and landing_table_velocities both use it.
double landing_table_entry_count(const LandingSettings& s);
/// The table's impact velocities: min, min + step, ... up to max (within half a step);
/// std::invalid_argument unless 1 .. kMaxLandingTableEntries of them.
std::vector<double> landing_table_velocities(const LandingSettings& s);

/// The braking horizon holds at most this many shooting intervals: memory grows by about
/// 24 kB an interval (100000 took 2.4 GB), so 5000 stay near 120 MB; the shipped
/// problem has 120.
inline constexpr int kMaxLandingIntervals = 5000;

/// Every value range-checked (docs/config.md). With `leg`, also the limits that depend on
/// it (check_limits_against_leg): the tools pass the leg they solve for.
LandingSettings read_landing_settings(const model::StrictNode& root, const model::Model* leg = nullptr);
LandingSettings load_landing_settings(const std::string& path, const model::Model* leg = nullptr);
/// Fingerprint of every value (the source path excluded).
std::uint64_t landing_settings_hash(const LandingSettings& s);

inline constexpr int kLandingNx = 6;  ///< [q(3), v(3)]
inline constexpr int kLandingNp = 6;  ///< [q_landing(2), Kp(2), Kd(2)]
inline constexpr int kLandingNw = kLandingNx + kLandingNp;
/// Physical = scale x solver value: every solver variable of order one.
inline constexpr std::array<double, kLandingNw> kLandingScale{1, 1, 1, 5, 5, 5, 1, 1, 100, 100, 10, 10};
/// Costs are in units of this many joules for the solver.
inline constexpr double kLandingCostScale = 10.0;

/// Per-node quantities (one function, one AD pass); which rows a stage constrains
/// is listed by LandingOcp::constrained_quantities.
enum LandingQuantity : int {
  kLqForceZ = 0,       ///< ground normal force on the tip [N]
  kLqConePlus,         ///< f_x - mu_d f_z <= 0
  kLqConeMinus,        ///< -f_x - mu_d f_z <= 0
  kLqCurrentHip,       ///< i_q [A]
  kLqCurrentKnee,
  kLqKneeHeight,       ///< [m]
  kLqBatteryPower,     ///< total power into the battery [W], inductive term dropped
  kLqRegenPower,       ///< its smooth positive part [W]
  // node 0 only (the impact)
  kLqLandingHip,       ///< q_hip - q_landing_hip
  kLqLandingKnee,
  kLqTipHeight,        ///< [m]
  kLqTipX,             ///< tip x minus hip x [m] (the foot placement)
  kLqImpactVz, kLqImpactVhip, kLqImpactVknee,  ///< v - v_plus(q, v_minus)
  kLqImpulseConePlus,  ///< Lambda_x - mu_d Lambda_z <= 0
  kLqImpulseConeMinus,
  kLqImpactLoss,       ///< kinetic energy lost at the impact [J]
  // last node only (static equilibrium): the knee's acceleration with the joints at rest
  // in the node's configuration [rad/s^2]. Zero: the impedance holds the leg against
  // gravity there, so it does not creep on after the horizon (tip held, one degree of
  // freedom, and the knee angle moves with it wherever the knee is bent).
  kLqRestAccelKnee,
  kNumLandingQuantities
};

template <class S>
Eigen::Matrix<S, kNumLandingQuantities, 1> landing_node_quantities(const model::Model& m, const LandingSettings& s,
                                                                   double impact_velocity_mps,
                                                                   const Eigen::Matrix<S, kLandingNw, 1>& w_physical);

/// One RK4 step of the closed-loop stance dynamics (physical units), w = (x, p).
template <class S>
Eigen::Matrix<S, kLandingNx, 1> landing_rk4_step(const model::Model& m, const Eigen::Matrix<S, kLandingNw, 1>& w,
                                                 const S& dt);

/// Problem 40 for one impact velocity.
class LandingOcp final : public sqp::OcpProblem {
 public:
  /// `model` must carry the rotor inertia in B (the simulator's model).
  LandingOcp(const model::Model& model, const LandingSettings& settings, double impact_velocity_mps);
  std::string name() const override { return "landing"; }
  int num_stages() const override { return s_.intervals; }
  int num_parameters() const override { return kLandingNp; }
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
  /// kFast (the default): landing_derivatives.cpp's closed-form path; kReference: one
  /// nested-dual pass over the stage function.
  bool set_derivative_path(sqp::DerivativePath path) override {
    path_ = path;
    return true;
  }

  /// The initial point: a rollout of the model from these gains.
  void set_start(const LandingGains& g);
  const std::vector<int>& constrained_quantities(int stage) const;
  double impact_velocity_mps() const { return v_impact_; }
  /// Gains and node states of a flat solution (OcpLayout order).
  LandingGains gains_of(const Eigen::VectorXd& z) const;
  std::vector<Eigen::Matrix<double, kLandingNx, 1>> states_of(const Eigen::VectorXd& z) const;

 private:
  /// The fast path; without `hessian` (and its weights) the first derivatives only.
  bool fast_derivatives(int stage, sqp::ConstVec x, sqp::ConstVec p, double cost_weight,
                        const sqp::ConstVec* dynamics_weights, const sqp::ConstVec* path_weights,
                        sqp::Vec cost_gradient, sqp::Mat dynamics_jacobian, sqp::Mat path_jacobian,
                        sqp::Mat* hessian) const;
  const model::Model& model_;
  model::LegTermsParameters terms_;
  sqp::DerivativePath path_ = sqp::DerivativePath::kFast;
  LandingSettings s_;
  double v_impact_;
  std::vector<int> first_rows_, rows_, last_rows_;
  LandingGains start_;
  std::vector<Eigen::Matrix<double, kLandingNx, 1>> guess_;
};

/// The discrete model's trajectory (nodes 0..N) for given gains: the impact map, then RK4.
std::vector<Eigen::Matrix<double, kLandingNx, 1>> landing_rollout(const model::Model& m, const LandingSettings& s,
                                                                  double impact_velocity_mps, const LandingGains& g,
                                                                  int substeps = 1);

/// What a landing does in the optimiser's model (a rollout, limits checked at nodes).
struct LandingEvaluation {
  double impact_velocity_mps = 0;
  double regen_energy_j = 0;       ///< trapezoid of max(p_batt, 0) (exact positive part)
  double impact_loss_j = 0;
  std::array<double, 2> impulse_ns{};  ///< (x, z)
  double touchdown_tip_x_from_hip_m = 0;  ///< where the foot stays through the stance
  double impulse_cone_ratio = 0;   ///< |Lambda_x| / Lambda_z
  double max_force_cone_ratio = 0; ///< max |f_x| / f_z over nodes
  double min_normal_force_n = 0;
  double max_abs_iq_a = 0;         ///< both joints
  std::array<double, 2> max_abs_iq_joint_a{};  ///< hip, knee (each against its own drive's peak)
  double min_knee_height_m = 0, min_hip_height_m = 0;
  std::array<double, 2> min_q_rad{}, max_q_rad{};
  double final_speed_si = 0;       ///< max |v| at the last node
  double final_rest_accel_knee_radps2 = 0;  ///< knee acceleration at rest in the last node's pose
  /// Against the real limits (mu of the leg, joint limits, peak current, ground).
  bool within_real_limits = false;
  std::string first_violation;
};
LandingEvaluation evaluate_landing(const model::Model& m, const LandingSettings& s, double impact_velocity_mps,
                                   const LandingGains& g, int substeps = 1);

enum class LandingSolver { kSqp, kIpopt };

struct LandingStartReport {
  std::string name;
  bool converged = false;
  bool acceptable = false;
  std::string status;
  int iterations = 0;
  double solve_time_s = 0;
  double objective = 0;
  LandingGains gains;
};

struct LandingResult {
  bool converged = false;   ///< to the tolerance
  bool acceptable = false;  ///< only to the solver's acceptable level (reported, used if nothing converged)
  std::string status;
  std::string solver;
  int iterations = 0;       ///< of the best start
  int total_iterations = 0;
  double solve_time_s = 0;  ///< all starts
  double objective = 0;
  int best_start = -1;
  LandingGains gains;
  LandingEvaluation predicted;  ///< at the design velocity, on the solution's nodes
  std::vector<Eigen::Matrix<double, kLandingNx, 1>> states;
  Eigen::VectorXd z, lambda, bound_multipliers;
  std::vector<LandingStartReport> starts;
};

/// Solves from one start.
LandingResult solve_landing_from(const model::Model& m, const LandingSettings& s, double impact_velocity_mps,
                                 const LandingStart& start, LandingSolver solver, std::ostream* log);
/// Every start of the settings; the best converged one wins (else the best acceptable one).
LandingResult solve_landing(const model::Model& m, const LandingSettings& s, double impact_velocity_mps,
                            LandingSolver solver, std::ostream* log);

/// Throws std::invalid_argument naming the value unless 0 < v <= the table's maximum.
void check_impact_velocity(const LandingSettings& s, double impact_velocity_mps);

/// The provenance's source commit: `git rev-parse HEAD` of the repository at repo_dir,
/// with "-dirty" appended when the tracked or untracked (not ignored) files under any of
/// `paths` (relative to the repository's top) differ from it, so a table computed from
/// uncommitted code says so; "unknown" outside a git repository or without git.
std::string source_commit(const std::string& repo_dir, const std::vector<std::string>& paths);

/// The generated C++ source of the landing table (trajectories/generated/landing_table.cpp).
struct LandingTableRow {
  double impact_velocity_mps;
  LandingResult result;
};
std::string landing_table_source(const std::vector<LandingTableRow>& rows, const LandingSettings& s,
                                 std::uint64_t leg_config_hash, const std::string& solver, const std::string& commit);

}  // namespace springbok::offline_opt
