#pragma once
// Touchdown impact maps (paper Sec. III-D, eqs. 22-32). Three models, named so that
// nobody confuses them:
//   impact_vertical_impulse  the paper's eq. 31 assumption: the impulse is purely
//                            normal, the tip's normal velocity becomes zero and it may
//                            slide; its ratio is the paper's impact ratio (eq. 32).
//   impact_sticking          both tip velocity components become zero.
//   impact_coulomb           the physical one: sticks while the sticking impulse is
//                            inside the friction cone, else slides on the cone's edge.
// All are inelastic and take B from the model (rotor inertia per its options).
#include "springbok/model/leg_model.hpp"

namespace springbok::model {

struct ImpactResult {
  Vec3 v_plus = Vec3::Zero();    ///< post-impact generalised velocity
  Vec2 impulse_ns = Vec2::Zero();  ///< ground impulse on the tip (world x, z)
  double energy_lost_j = 0;      ///< kinetic energy before minus after (>= 0)
  bool sliding = false;          ///< the tip slides tangentially after the impact
};

ImpactResult impact_vertical_impulse(const Model& m, const Vec3& q, const Vec3& v_minus);
ImpactResult impact_sticking(const Model& m, const Vec3& q, const Vec3& v_minus);
ImpactResult impact_coulomb(const Model& m, const Vec3& q, const Vec3& v_minus, double friction_coefficient);

/// The paper's impact ratio rho = f_n / v_fall = -1 / (J B^-1 J^T)_zz (eq. 32) for a
/// vertical fall landing in joint configuration (q_hip, q_knee) [N s / m].
double impact_ratio_vertical_impulse(const Model& m, double q_hip, double q_knee);
/// The same ratio for the sticking impact: -((J B^-1 J^T)^-1)_zz.
double impact_ratio_sticking(const Model& m, double q_hip, double q_knee);

}  // namespace springbok::model
