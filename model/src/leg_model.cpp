#include "springbok/model/leg_model.hpp"

namespace springbok::model {

Model Model::from_config(const LegConfig& c, ModelOptions options) {
  Model m;
  m.config = c;
  m.options = options;
  m.gravity_mps2 = c.gravity_mps2;
  m.m_base = c.base.mass_kg;
  m.m_femur = c.femur.mass_kg;
  m.m_shin = c.shin.mass_kg;
  m.total_mass_kg = m.m_base + m.m_femur + m.m_shin;
  m.com_base = Vec2(c.base.com_m[0], c.base.com_m[1]);
  m.com_femur = Vec2(c.femur.com_m[0], c.femur.com_m[1]);
  m.com_shin = Vec2(c.shin.com_m[0], c.shin.com_m[1]);
  m.iyy_femur = c.femur.iyy_kgm2;
  m.iyy_shin = c.shin.iyy_kgm2;
  m.knee_in_femur = Vec2(0.0, -c.thigh_length_m);
  m.tip_in_shin = Vec2(0.0, -c.shank_length_m);
  m.s_hip = c.joints[0].axis_sign;
  m.s_knee = c.joints[1].axis_sign;
  for (int j = 0; j < kNumActuated; ++j) {
    const ActuatorConfig& a = c.actuators[j];
    m.reflected_rotor_inertia[j] = a.rotor_inertia_kgm2 * a.gear_ratio * a.gear_ratio;
  }
  return m;
}

double kinetic_energy(const Model& m, const Vec3& q, const Vec3& v) {
  Data d;
  compute_dynamics_terms<double>(m, q, v, d);
  return 0.5 * v.dot(d.B * v);
}

double potential_energy(const Model& m, const Vec3& q) {
  Kinematics k;
  forward_kinematics<double>(m, q, Vec3::Zero(), k);
  return m.total_mass_kg * m.gravity_mps2 * k.com.y();
}

}  // namespace springbok::model
