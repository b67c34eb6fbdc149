#pragma once
// The leg's dynamics terms with their first and second derivatives in closed form:
// B(q), h(q, v), J_tip(q), Jdot_tip v, J_com(q) and the hip-relative positions of tip,
// knee and CoM. The closed form is generated (scripts/generate_leg_terms.py, sympy with
// common subexpressions eliminated) from leg_model.hpp's definitions, parametric in the
// Model's values: any leg config works without regenerating. It is the base of the fast
// exact derivatives (fast_derivatives.hpp); tests/model/fast_derivatives_test.cpp checks
// it against leg_model.hpp and the nested duals.
#include "springbok/model/leg_model.hpp"

namespace springbok::model {

/// A term and its derivatives in z = (q_hip, q_knee, v_hip, v_knee); z_base and v_base
/// do not enter the terms (the guide only translates the leg).
/// Not initialised by default (the generated code writes every entry it is asked for;
/// Term2{} is zero).
struct Term2 {
  double v;
  double d[4];
  double dd[4][4];  ///< lower triangle only (dd[a][b], b <= a): use second(a, b)
  double second(int a, int b) const { return a >= b ? dd[a][b] : dd[b][a]; }
};

/// The Model's values the generated code reads.
struct LegTermsParameters {
  double m_base, m_femur, m_shin, com_femur_x, com_femur_z, com_shin_x, com_shin_z, iyy_femur, iyy_shin;
  double knee_x, knee_z, tip_x, tip_z, s_hip, s_knee, gravity;
};
LegTermsParameters leg_terms_parameters(const Model& m);

struct LegTerms {
  Term2 B[3][3];      ///< lower triangle (B[i][j], j <= i): use b(i, j); with the rotor as the options say
  Term2 h[3];         ///< B a + h = tau + J_tip^T f
  Term2 J_tip[2][3];  ///< column 0 (the guide) is (0, 1)
  Term2 J_com[2][3];
  Term2 Jdot_v_tip[2];
  Term2 tip_rel[2], knee_rel[2], com_rel[2];  ///< positions minus the hip's (0, z_base)
  const Term2& b(int i, int j) const { return i >= j ? B[i][j] : B[j][i]; }
};

/// The generated closed form (model/src/leg_terms_generated.cpp); the first-order one
/// leaves every `dd` untouched.
void leg_terms_generated(const LegTermsParameters& p, double q1, double q2, double v1, double v2, LegTerms& out);
void leg_terms_generated_first_order(const LegTermsParameters& p, double q1, double q2, double v1, double v2,
                                     LegTerms& out);

/// The terms at (q, v) for model m: the generated ones, the rotor inertia in B when the
/// model's options say so, the constant columns and the base's CoM offset. With
/// `second_order` false the second derivatives are left as they were.
void leg_terms(const Model& m, const LegTermsParameters& p, const Vec3& q, const Vec3& v, LegTerms& out,
               bool second_order = true);

}  // namespace springbok::model
