#pragma once
// The foot-placement pairing check: a thrust table and a landing table fit together only
// if the landing puts the foot where the thrust's start pose has it.
//
// Why: after a landing the foot stays where it touched down (rigid stance, no slip by
// design) and the hip moves vertically only on the guide, so with the tip stuck the
// stance has one free coordinate. Recover can reach the thrust's start pose only if the
// touchdown tip x (relative to the hip) equals the start pose's tip x; otherwise the
// thrust starts from the nearest pose on the foot's one-coordinate family and its stiff
// impedance pushes the stuck foot sideways for the whole stance. Every stance uses one tip
// x (config/takeoff.yaml and config/landing.yaml, stance.tip_x_from_hip_m); this check
// refuses a pair of tables made for different ones. Tip x comes from model/'s kinematics.
//
// Run-time side: stance_placement() and stance_placement_fits() allocate nothing (one
// forward-kinematics evaluation per sampled landing); check_stance_placement() builds
// the message for tools and start-up logs.
#include <string>

#include "springbok/model/leg_model.hpp"
#include "springbok/trajectories/landing_table.hpp"
#include "springbok/trajectories/thrust_table.hpp"

namespace springbok::trajectories {

/// Largest |landing tip x - thrust start tip x| accepted [m].
///
/// Why 1 mm: the thrust's start blend (executive.yaml thrust.start_blend_s) fades the
/// start pose error Recover leaves out of the set point over 0.1 s, so it turns a step
/// into a ramp; it cannot remove an error the stuck foot makes permanent. With the foot
/// off by dx, the thrust's joint impedance (3000 Nm/rad on both joints) ends up pushing
/// the foot sideways with k_x dx, k_x = Kp / |d tip_x / d q|^2 the impedance's stiffness
/// along x seen at the tip with the hip free to move vertically. The take-off plans its
/// contact force inside a design friction cone 0.5 against the leg's 0.6
/// (config/takeoff.yaml), a reserve of 0.1 x the 118.3 N standing weight = 11.8 N at the
/// start, used up by dx = 11.8 N / k_x. That depends on the start pose: 1.06 mm for a
/// deep crouch [1.439, 2.133] rad (|d tip_x / d q| = 0.52 m/rad, k_x 11.1 N/mm),
/// 1.64..2.44 mm for the start poses of the shipped tables (0.65..0.79 m/rad). So 1 mm,
/// below all of them: a pair within it starts the thrust with most of the friction
/// reserve the take-off was designed with. Tables made with the tip x free (a thrust at
/// -0.0087 m against landings at +0.005..+0.06 m) are 13-69 times outside.
inline constexpr double kStancePlacementToleranceM = 1e-3;

/// Tip x minus hip x [m] of the joint angles (hip, knee) [rad].
double tip_x_from_hip_m(const model::Model& m, const double q_rad[2]);

struct StancePlacement {
  double thrust_tip_x_m = 0;        ///< the thrust table's first sample (its start pose)
  double landing_tip_x_min_m = 0;   ///< over the landing table's entries and the
  double landing_tip_x_max_m = 0;   ///< lookup's blends between them (1/4, 1/2, 3/4)
  double worst_offset_m = 0;        ///< largest |landing tip x - thrust tip x|
  double worst_landing_tip_x_m = 0;      ///< the landing tip x where it occurs
  double worst_impact_velocity_mps = 0;  ///< where that landing is
  bool fits = false;                ///< worst_offset_m <= kStancePlacementToleranceM (and all finite)
};

/// Where each table puts the foot. The optimised entries only: the landing table's
/// `baseline` is the fixed hand-chosen comparison landing of issue 6 (q [0.6, 0.6],
/// tip x -0.169 m) and does not claim the placement. Allocation-free.
StancePlacement stance_placement(const ThrustTable& thrust, const LandingTable& landing, const model::Model& m);
inline bool stance_placement_fits(const ThrustTable& thrust, const LandingTable& landing, const model::Model& m) {
  return stance_placement(thrust, landing, m).fits;
}

/// Empty when the tables fit; otherwise the message to refuse them with, naming both
/// tables (name and generating commit), both tip x values and the tolerance. Allocates.
std::string check_stance_placement(const ThrustTable& thrust, const LandingTable& landing, const model::Model& m);

}  // namespace springbok::trajectories
