#pragma once
// Event-exact hybrid simulation of the leg on its guide (docs/sim.md).
//
// CVODE integrates q, v and five energy integrals; its root finding locates every
// event (touchdown, lift-off, slip, stick, joint end stops, knee/hip on the ground,
// the guide's lower end); each event applies its map (model/'s impact maps) and
// CVodeReInit restarts the integrator. Control runs at exact ticks (CVodeSetStopTime).
// All physics comes from model/: B, h, J, stance forces, the actuator and battery.
#include <array>
#include <memory>
#include <string>
#include <vector>

#include "springbok/model/leg_model.hpp"
#include "springbok/sim/controller.hpp"
#include "springbok/sim/sim_config.hpp"

namespace springbok::sim {

enum class Phase {
  kFlight = 0,    ///< tip above the ground
  kStick = 1,     ///< tip held (both tip velocity components zero)
  kSlide = 2,     ///< tip on the ground, sliding; friction on the cone's edge
  kCompliant = 3, ///< compliant contact model, tip below the ground
  kClamped = 4,   ///< base held on the guide (RunOptions::base_clamped): joints move, a_z = 0
};
const char* to_string(Phase p);

enum class EventKind {
  kTouchdown,      ///< tip reached z = 0 going down: impact map applied
  kLiftoff,        ///< normal force reached zero
  kSlip,           ///< tangential force reached the friction cone
  kStick,          ///< sliding velocity reached zero and the cone holds
  kSlideReversal,  ///< sliding velocity reached zero, the cone does not hold: slides back
  kEndStop,        ///< a joint reached its position limit (counted; no stop torque modelled)
  kKneeGround,     ///< the knee reached z = 0: run ends
  kHipGround,      ///< the hip reached z = 0: run ends
  kGuideEnd,       ///< the base reached the guide's lower end: run ends
  kContactStart,   ///< compliant model: tip entered the ground
  kContactEnd,     ///< compliant model: tip left the ground
  kJam,            ///< sliding would need a pulling ground (Painlevé, normal gain <= 0): the tip sticks
};
const char* to_string(EventKind k);

enum class Termination {
  kDuration,
  kSettled,
  kKneeGround,
  kHipGround,
  kGuideEnd,
  kTooManyEvents,
  kIntegratorFailure,
  kControllerFinished,  ///< Controller::finished() said so after a tick
};
const char* to_string(Termination t);

struct LegState {
  model::Vec3 q = model::Vec3::Zero();
  model::Vec3 v = model::Vec3::Zero();
};

struct Event {
  double time_s = 0;
  EventKind kind = EventKind::kTouchdown;
  int joint = -1;                ///< end stops: 0 hip, 1 knee
  Phase phase_before = Phase::kFlight, phase_after = Phase::kFlight;
  model::Vec3 q = model::Vec3::Zero();
  model::Vec3 v_minus = model::Vec3::Zero(), v_plus = model::Vec3::Zero();
  model::Vec2 impulse_ns = model::Vec2::Zero();  ///< touchdown: ground impulse on the tip (x, z)
  double energy_lost_j = 0;                     ///< touchdown: kinetic energy lost
  bool sliding = false;                         ///< touchdown: the impact map slid
};

/// Energy integrals since the start of the run [J].
struct EnergyLedger {
  double battery_net_j = 0;    ///< integral of the total power into the battery
  double regen_j = 0;          ///< integral of its positive part (paper's e_reg)
  double copper_j = 0;         ///< 1.5 R i_q^2, both drives
  double friction_j = 0;       ///< joint friction: integral of friction(qdot) qdot
  double contact_work_j = 0;   ///< work of the ground force on the tip (sliding: < 0)
  double impact_loss_j = 0;    ///< kinetic energy lost in impact maps
  double projection_loss_j = 0;  ///< kinetic energy removed by stance projections
};

/// One row of the log: at every control tick and just before and after every event.
struct LogRow {
  double time_s = 0;
  Phase phase = Phase::kFlight;
  model::Vec3 q = model::Vec3::Zero(), v = model::Vec3::Zero();
  JointCommands command{};
  std::array<double, 2> iq_a{};            ///< drive current (after the clamp)
  std::array<double, 2> joint_torque_nm{}; ///< generalised joint torque Kt i_q / eta - friction
  std::array<double, 2> measured_q_rad{}, measured_v_rad_per_s{}, measured_iq_a{};
  model::Vec2 contact_force_n = model::Vec2::Zero();
  model::Vec2 tip_m = model::Vec2::Zero();
  double battery_power_w = 0;              ///< total power into the battery
  double bus_voltage_v = 0, bus_current_a = 0;
  double mechanical_energy_j = 0;          ///< kinetic (rotors included) + potential
  EnergyLedger energy;
  int event = -1;                          ///< index into RunResult::events, or -1 at ticks
};

struct RunOptions {
  bool stop_when_settled = true;
  bool record_log = true;
  /// Holds the base on the guide for the whole run (an excitation run with the leg in
  /// the air): the hip must be more than the leg length above the ground.
  bool base_clamped = false;
};

struct IntegratorStats {
  long steps = 0, rhs_evals = 0, root_evals = 0, reinits = 0, projections = 0;
  long current_limit_switches = 0;  ///< the i_q clamp engaged or released (a restart each)
  long grazing_touches = 0;         ///< touchdown roots with the tip not approaching: no impact
};

struct RunResult {
  std::vector<Event> events;
  std::vector<LogRow> log;
  Termination termination = Termination::kDuration;
  std::string message;            ///< integrator failure details
  double end_time_s = 0;
  LegState final_state;
  Phase final_phase = Phase::kFlight;
  EnergyLedger energy;
  double initial_mechanical_energy_j = 0, final_mechanical_energy_j = 0;
  double peak_normal_force_n = 0;  ///< over internal integrator steps in contact
  double max_abs_iq_a = 0;         ///< over internal steps
  int end_stop_hits = 0;
  bool settled = false;
  IntegratorStats stats;
  const Event* first(EventKind k) const;
};

class LegSimulator {
 public:
  /// Builds the model with the rotor inertia in B (it is physically there).
  LegSimulator(const model::LegConfig& leg, const SimConfig& config);
  ~LegSimulator();
  LegSimulator(const LegSimulator&) = delete;
  LegSimulator& operator=(const LegSimulator&) = delete;

  const model::Model& model() const;
  const SimConfig& config() const;

  /// Simulates from `initial` (tip above ground: flight; tip at or below: stance)
  /// for `duration_s`, ticking `controller` at the control rate.
  RunResult run(const LegState& initial, Controller& controller, double duration_s, const RunOptions& options = {});

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Mechanical energy (kinetic with rotors + potential) as the simulator counts it.
double mechanical_energy(const model::Model& m, const LegState& s);

/// The CSV log: one header line, one row per LogRow; numbers printed with %.17g
/// (round-trip exact, so identical runs give identical bytes).
void write_csv(std::ostream& out, const RunResult& r);

}  // namespace springbok::sim
