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
  if (stick.y() >= 0.0 && std::abs(stick.x()) <= mu * stick.y()) return apply_impulse(t, v_minus, stick);
  // Slide on an edge of the cone: impulse f_n (sigma mu, 1), f_n >= 0 chosen so the
  // normal velocity becomes zero, and friction must oppose the slip that remains
  // (sigma * tangential velocity <= 0). For one contact in the plane one edge
  // satisfies both: the velocity-level frictional impact problem has a solution.
  const double vz = t.J.row(1).dot(v_minus);
  for (const double sigma : {stick.x() >= 0.0 ? 1.0 : -1.0, stick.x() >= 0.0 ? -1.0 : 1.0}) {
    const Vec2 dir(sigma * mu, 1.0);
    const double normal_gain = t.lambda_inv.row(1).dot(dir);
    if (normal_gain <= 0.0) continue;
    const double f_n = -vz / normal_gain;
    if (f_n < 0.0) continue;
    ImpactResult r = apply_impulse(t, v_minus, f_n * dir);
    if (sigma * t.J.row(0).dot(r.v_plus) > 1e-12 * std::max(1.0, std::abs(vz))) continue;
    r.sliding = true;
    return r;
  }
  // Neither edge works only when no impulse in the cone can stop the normal motion
  // (impact jam, possible for mu beyond the configuration's critical value): the
  // contact then sticks, the limiting behaviour of Coulomb friction.
  return apply_impulse(t, v_minus, stick);
}

double impact_ratio_vertical_impulse(const Model& m, double q_hip, double q_knee) {
  const ImpactTerms t = impact_terms(m, vertical_fall(q_hip, q_knee));
  return -1.0 / t.lambda_inv(1, 1);
}

double impact_ratio_sticking(const Model& m, double q_hip, double q_knee) {
  const ImpactTerms t = impact_terms(m, vertical_fall(q_hip, q_knee));
  return -detail::inverse2<double>(t.lambda_inv)(1, 1);
}

}  // namespace springbok::model
