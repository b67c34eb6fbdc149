#include "springbok/model/leg_terms.hpp"

namespace springbok::model {

LegTermsParameters leg_terms_parameters(const Model& m) {
  return {m.m_base,          m.m_femur,         m.m_shin,         m.com_femur.x(),   m.com_femur.y(),  m.com_shin.x(),
          m.com_shin.y(),    m.iyy_femur,       m.iyy_shin,       m.knee_in_femur.x(), m.knee_in_femur.y(),
          m.tip_in_shin.x(), m.tip_in_shin.y(), m.s_hip,          m.s_knee,          m.gravity_mps2};
}

void leg_terms(const Model& m, const LegTermsParameters& p, const Vec3& q, const Vec3& v, LegTerms& out,
               bool second_order) {
  if (second_order)
    leg_terms_generated(p, q[1], q[2], v[1], v[2], out);
  else
    leg_terms_generated_first_order(p, q[1], q[2], v[1], v[2], out);
  if (m.options.rotor_inertia_in_mass_matrix) {
    out.B[1][1].v += m.reflected_rotor_inertia[0];
    out.B[2][2].v += m.reflected_rotor_inertia[1];
  }
  for (Term2* column0 : {&out.J_tip[0][0], &out.J_tip[1][0], &out.J_com[0][0], &out.J_com[1][0]}) *column0 = Term2{};
  out.J_tip[1][0].v = 1.0;
  out.J_com[1][0].v = 1.0;
  for (int i = 0; i < 2; ++i) out.com_rel[i].v += m.m_base / m.total_mass_kg * m.com_base[i];
}

}  // namespace springbok::model
