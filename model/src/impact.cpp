#include "springbok/model/impact.hpp"

#include <cmath>

namespace springbok::model {

namespace {

struct ImpactTerms {
  Mat3 B;
  Mat23 J;
  Eigen::Matrix<double, 3, 2> Binv_Jt;
  Mat2 lambda_inv;  // J B^-1 J^T
};

ImpactTerms impact_terms(const Model& m, const Vec3& q) {
  Data d;
  compute_dynamics_terms<double>(m, q, Vec3::Zero(), d);
  ImpactTerms t;
  t.B = d.B;
  t.J = d.kin.J_tip;
  t.Binv_Jt = d.B.llt().solve(t.J.transpose());
  t.lambda_inv = t.J * t.Binv_Jt;
  return t;
}

ImpactResult apply_impulse(const ImpactTerms& t, const Vec3& v_minus, const Vec2& impulse) {
  ImpactResult r;
  r.impulse_ns = impulse;
  r.v_plus = v_minus + t.Binv_Jt * impulse;
  r.energy_lost_j = 0.5 * (v_minus.dot(t.B * v_minus) - r.v_plus.dot(t.B * r.v_plus));
  return r;
}

Vec3 vertical_fall(double q_hip, double q_knee) { return Vec3(0.0, q_hip, q_knee); }

}  // namespace

ImpactResult impact_vertical_impulse(const Model& m, const Vec3& q, const Vec3& v_minus) {
  const ImpactTerms t = impact_terms(m, q);
  const double vz = t.J.row(1).dot(v_minus);
  ImpactResult r = apply_impulse(t, v_minus, Vec2(0.0, -vz / t.lambda_inv(1, 1)));
  r.sliding = std::abs(t.J.row(0).dot(r.v_plus)) > 0.0;
  return r;
}

ImpactResult impact_sticking(const Model& m, const Vec3& q, const Vec3& v_minus) {
  const ImpactTerms t = impact_terms(m, q);
  return apply_impulse(t, v_minus, -t.lambda_inv.llt().solve(t.J * v_minus));
}

ImpactResult impact_coulomb(const Model& m, const Vec3& q, const Vec3& v_minus, double mu) {
  const ImpactTerms t = impact_terms(m, q);
  const Vec2 stick = -t.lambda_inv.llt().solve(t.J * v_minus);
  if (std::abs(stick.x()) <= mu * stick.y()) return apply_impulse(t, v_minus, stick);
  // Slide on the cone's edge: impulse direction (sigma mu, 1), its tangential part on
  // the side the sticking impulse wanted, magnitude set so the normal velocity is zero.
  const double sigma = stick.x() > 0 ? 1.0 : -1.0;
  const Vec2 dir(sigma * mu, 1.0);
  const double normal_gain = t.lambda_inv.row(1).dot(dir);
  const double vz = t.J.row(1).dot(v_minus);
  if (normal_gain <= 0.0) {
    // No sliding impulse on the cone edge can stop the normal motion (impact jam):
    // the contact sticks, as the physical limit of Coulomb friction there.
    return apply_impulse(t, v_minus, stick);
  }
  ImpactResult r = apply_impulse(t, v_minus, dir * (-vz / normal_gain));
  r.sliding = true;
  return r;
}

double impact_ratio_vertical_impulse(const Model& m, double q_hip, double q_knee) {
  const ImpactTerms t = impact_terms(m, vertical_fall(q_hip, q_knee));
  return -1.0 / t.lambda_inv(1, 1);
}

double impact_ratio_sticking(const Model& m, double q_hip, double q_knee) {
  const ImpactTerms t = impact_terms(m, vertical_fall(q_hip, q_knee));
  return -t.lambda_inv.inverse()(1, 1);
}

}  // namespace springbok::model
