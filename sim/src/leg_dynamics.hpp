#pragma once
// The hybrid leg's continuous part (docs/sim.md, "State and integrator", "Events"): the
// ODE state's layout, the right-hand side of each phase with the drives and the energy
// integrals, the root functions, and the contact's consistency checks. No time
// stepping here: the integrators (ode_integrator.hpp) call it.
#include <array>

#include "springbok/model/impact.hpp"
#include "springbok/model/leg_model.hpp"
#include "springbok/sim/leg_sim.hpp"

namespace springbok::sim::detail {

// ODE state: q (3), v (3), then energy integrals, all in the error control.
inline constexpr int kNy = 11;
inline constexpr int kQ = 0, kV = 3, kEBatt = 6, kERegen = 7, kECopper = 8, kEFric = 9, kEContact = 10;

// Root functions; the meaning of 0-2 depends on the phase (see root_values()).
inline constexpr int kNumRoots = 12;
inline constexpr int kRootPrimary = 0;   // flight: tip z; stick/slide: normal force; compliant: tip z
inline constexpr int kRootSecond = 1;    // stick: mu fn - ft; slide: tip tangential velocity
inline constexpr int kRootThird = 2;     // stick: mu fn + ft
inline constexpr int kRootHipMax = 3, kRootHipMin = 4, kRootKneeMax = 5, kRootKneeMin = 6;
inline constexpr int kRootKnee = 7, kRootHip = 8, kRootGuide = 9;
inline constexpr int kRootCurrentHip = 10, kRootCurrentKnee = 11;  // |i_q demanded| = limit: the clamp's kink

/// Contact modes of a tip on the ground with zero normal velocity (LegDynamics::contact_mode).
enum class ContactMode { kFree, kStick, kSlide, kSlideNegative, kSlidePositive, kJam };

/// Everything the right-hand side yields at one state.
struct Eval {
  model::Vec3 a = model::Vec3::Zero();
  model::Vec2 f = model::Vec2::Zero();
  std::array<double, 2> iq{}, tau{}, fric{};
  std::array<double, 2> iq_demand{};  ///< before the current clamp
  double p_batt = 0, copper = 0, fric_power = 0, contact_power = 0;
  double slide_normal_gain = 1;  ///< slide: d(tip normal acceleration)/d f_n on the cone's edge
  model::Vec2 tip = model::Vec2::Zero(), tip_v = model::Vec2::Zero();
  double knee_z = 0;
};

/// The leg's dynamics in its present hybrid mode: the phase and the discrete state
/// besides y (the held command, the stick's anchor, the slide's direction).
class LegDynamics {
 public:
  LegDynamics(const model::LegConfig& leg, const SimConfig& config);

  const model::Model m;
  const SimConfig cfg;
  const double tick_s;

  // Hybrid state besides y.
  Phase phase = Phase::kFlight;
  JointCommands cmd{};
  model::Vec2 anchor = model::Vec2::Zero();  // stick: the held tip point
  double slide_sigma = 1;                    // slide: direction of the tip's tangential velocity
  // Flight: the touchdown root is the tip this far below the ground. A flight that
  // begins at a lift-off starts on the ground (within the stance's drift tolerance, either
  // side), and CVODE reports no root whose function starts at or below zero: when such a
  // tip turned into the ground (its normal acceleration ~0 at a force that vanished, its
  // sign changing within microseconds as the joints move) no touchdown came and the tip
  // sank 0.4 m through the ground (campaign run 57's fall, docs/sim.md). Ten times the
  // drift tolerance makes the root start positive; the landing it locates is 1e-8 m deep
  // (3.6e-8 m/s of extra impact speed at 2.7 m/s). A run that starts in flight keeps 0.
  double touchdown_root_depth_m = 0;
  long rhs_evals = 0, root_evals = 0;

  void evaluate(const double* Y, Eval& e);
  /// ydot = f(y); false when the acceleration is not finite (the step is retried smaller).
  bool rhs(const double* Y, double* D);
  void root_values(const double* Y, double* g);
  /// Each root's crossing direction in the present phase (+1 rising, -1 falling, 0 both).
  void root_directions(int* dir) const;

  static LegState state(const double* Y);
  static void set_state(double* Y, const LegState& s);
  static EnergyLedger ledger(const double* Y, const EnergyLedger& discrete);

  /// Projects the state onto the stance constraints (stick: tip at the anchor, tip
  /// velocity zero; slide: normal components only) in the metric of B, which is the
  /// impulsive (physically consistent) correction. Returns the mechanical energy removed.
  double project(LegState& s) const;
  double liftoff_root_depth_m() const { return 10.0 * cfg.contact.projection_position_tolerance_m; }
  bool drift_exceeds(const LegState& s) const;
  /// The normal gain of sliding with direction `sigma` from state st: the tip's normal
  /// acceleration per unit f_n with f = f_n (-sigma mu, 1). At or below zero sliding has
  /// no consistent contact force (Painlevé's paradox).
  double slide_normal_gain(const LegState& st, double sigma) const;
  /// The consistent contact mode of a tip on the ground with zero normal velocity, at
  /// acceleration level (Coulomb's law as a complementarity problem for one point):
  /// free if the tip's free normal acceleration is >= 0 (the ground need not push);
  /// else, with the tip at rest tangentially, stick if the sticking force is inside the
  /// cone, else the slide whose tangential acceleration agrees with its direction; with
  /// the tip sliding (direction `sigma`), that slide. kJam when no mode is consistent
  /// (Painleve: a slide whose normal gain is <= 0). For mu |G_xn| < G_nn (G = J B^-1 J^T)
  /// exactly one mode is consistent (free and stick together would need c <= mu |b|),
  /// so the order of the checks only matters in the Painleve case.
  ContactMode contact_mode(const LegState& st, bool tangential_rest, double sigma) const;
  model::ImpactResult impact(const LegState& s) const;

 private:
  void drive(const model::Vec3& q, const model::Vec3& v, Eval& e) const;

  double compliant_damping_n_s_per_m_;
  model::Data d_;  // workspace
};

}  // namespace springbok::sim::detail
