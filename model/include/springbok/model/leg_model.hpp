#pragma once
// The leg's rigid-body physics, once: kinematics, mass matrix, bias forces, forward
// dynamics in flight and stance, inverse dynamics. Model/Data split as in Pinocchio:
// `Model` is immutable parameters, `DataTpl<S>` a fixed-size workspace (no heap).
//
// Everything is templated on the scalar so that automatic differentiation gives
// exact first and second derivatives (see derivatives.hpp).
//
// Planar geometry in the x-z plane. q = [z_base, q_hip, q_knee]. A body's absolute
// pitch is a1 = s_hip q_hip (femur), a2 = a1 + s_knee q_knee (shin), with s the
// joint's axis sign; at q = 0 the leg hangs straight down below the hip.
#include <cmath>

#include <Eigen/Core>
#include <Eigen/Cholesky>

#include "springbok/model/leg_config.hpp"

namespace springbok::model {

template <class S> using Vec2T = Eigen::Matrix<S, 2, 1>;
template <class S> using Vec3T = Eigen::Matrix<S, 3, 1>;
template <class S> using Mat2T = Eigen::Matrix<S, 2, 2>;
template <class S> using Mat3T = Eigen::Matrix<S, 3, 3>;
template <class S> using Mat23T = Eigen::Matrix<S, 2, 3>;
using Vec2 = Vec2T<double>;
using Vec3 = Vec3T<double>;
using Mat2 = Mat2T<double>;
using Mat3 = Mat3T<double>;
using Mat23 = Mat23T<double>;

struct ModelOptions {
  /// Adds the reflected rotor inertia Ir / eta^2 to the joint diagonal of B. With it
  /// on, a joint's generalised torque is the drive torque Kt i_q / eta minus
  /// friction; with it off (the paper's optimisation model) it is the link torque.
  bool rotor_inertia_in_mass_matrix = false;
};

/// Immutable parameters of the leg, derived from a LegConfig.
struct Model {
  LegConfig config;
  ModelOptions options;
  double gravity_mps2 = 0;
  double total_mass_kg = 0;
  double m_base = 0, m_femur = 0, m_shin = 0;
  Vec2 com_base, com_femur, com_shin;  ///< in-plane CoM of each body in its own frame
  double iyy_femur = 0, iyy_shin = 0;  ///< the base does not rotate
  Vec2 knee_in_femur, tip_in_shin;     ///< (0, -length)
  double s_hip = 1, s_knee = 1;        ///< joint axis signs
  Vec2 reflected_rotor_inertia;        ///< Ir / eta^2 per joint [kg m^2]

  static Model from_config(const LegConfig& config, ModelOptions options = {});
  /// Full leg length, hip to tip, when straight.
  double leg_length_m() const { return config.thigh_length_m + config.shank_length_m; }
};

/// Positions (world x, z), Jacobians (2x3, columns [z_base, q_hip, q_knee]) and the
/// velocity-product accelerations Jdot * v of the points everyone needs.
template <class S>
struct KinematicsTpl {
  Vec2T<S> hip, knee, tip, com;
  Mat23T<S> J_knee, J_tip, J_com;
  Vec2T<S> Jdot_v_tip, Jdot_v_com;
};

/// Workspace of the dynamics algorithms.
template <class S>
struct DataTpl {
  KinematicsTpl<S> kin;
  Mat3T<S> B;           ///< generalised inertia
  Vec3T<S> h;           ///< Coriolis + gravity: B a + h = tau + J_tip^T f
  Vec3T<S> a;           ///< generalised acceleration
  Vec2T<S> contact_force;  ///< ground force on the tip (world x, z); zero in flight
  Mat2T<S> tip_inverse_inertia;  ///< Lambda^-1 = J_tip B^-1 J_tip^T
};
using Kinematics = KinematicsTpl<double>;
using Data = DataTpl<double>;

namespace detail {
// Rotation of an in-plane point p = (x, z) by pitch a about +y, and its derivative.
template <class S>
Vec2T<S> rotate(const S& a, const Vec2& p) {
  using std::cos;
  using std::sin;
  const S c = cos(a), s = sin(a);
  return Vec2T<S>(c * p.x() + s * p.y(), -s * p.x() + c * p.y());
}
template <class S>
Vec2T<S> rotate_d(const S& a, const Vec2& p) {  // d rotate / d a
  return rotate<S>(a, Vec2(p.y(), -p.x()));
}

/// Solves B X = R for symmetric positive definite 3x3 B by an unrolled Cholesky
/// factorisation: works for every scalar type, nested AutoDiff included (Eigen's
/// blocked LLT does not), and costs nothing at this size.
template <class S, int C>
Eigen::Matrix<S, 3, C> spd_solve3(const Mat3T<S>& B, const Eigen::Matrix<S, 3, C>& R) {
  using std::sqrt;
  const S l00 = sqrt(B(0, 0));
  const S l10 = B(1, 0) / l00, l20 = B(2, 0) / l00;
  const S l11 = sqrt(B(1, 1) - l10 * l10);
  const S l21 = (B(2, 1) - l20 * l10) / l11;
  const S l22 = sqrt(B(2, 2) - l20 * l20 - l21 * l21);
  Eigen::Matrix<S, 3, C> X;
  for (int c = 0; c < C; ++c) {
    const S y0 = R(0, c) / l00;
    const S y1 = (R(1, c) - l10 * y0) / l11;
    const S y2 = (R(2, c) - l20 * y0 - l21 * y1) / l22;
    X(2, c) = y2 / l22;
    X(1, c) = (y1 - l21 * X(2, c)) / l11;
    X(0, c) = (y0 - l10 * X(1, c) - l20 * X(2, c)) / l00;
  }
  return X;
}

/// Inverse of a 2x2 matrix by its adjugate.
template <class S>
Mat2T<S> inverse2(const Mat2T<S>& A) {
  const S det = A(0, 0) * A(1, 1) - A(0, 1) * A(1, 0);
  Mat2T<S> inv;
  inv << A(1, 1) / det, -A(0, 1) / det, -A(1, 0) / det, A(0, 0) / det;
  return inv;
}
}  // namespace detail

/// Positions, Jacobians and Jdot v of hip, knee, tip and CoM. Also gives the per-body
/// CoM Jacobians to crba via the optional outputs.
template <class S>
void forward_kinematics(const Model& m, const Vec3T<S>& q, const Vec3T<S>& v, KinematicsTpl<S>& k,
                        Mat23T<S>* J_femur = nullptr, Mat23T<S>* J_shin = nullptr) {
  using detail::rotate;
  using detail::rotate_d;
  const S a1 = S(m.s_hip) * q[1];
  const S a2 = a1 + S(m.s_knee) * q[2];
  const S w1 = S(m.s_hip) * v[1];
  const S w2 = w1 + S(m.s_knee) * v[2];
  const Vec2T<S> origin(S(0), q[0]);

  const Vec2T<S> knee_rel = rotate<S>(a1, m.knee_in_femur);
  const Vec2T<S> dknee = rotate_d<S>(a1, m.knee_in_femur);
  const Vec2T<S> femur_com = origin + rotate<S>(a1, m.com_femur);
  const Vec2T<S> dfemur_com = rotate_d<S>(a1, m.com_femur);
  k.hip = origin;
  k.knee = origin + knee_rel;
  const Vec2T<S> tip_rel = rotate<S>(a2, m.tip_in_shin);
  const Vec2T<S> dtip = rotate_d<S>(a2, m.tip_in_shin);
  const Vec2T<S> shin_com_rel = rotate<S>(a2, m.com_shin);
  const Vec2T<S> dshin_com = rotate_d<S>(a2, m.com_shin);
  k.tip = k.knee + tip_rel;
  const Vec2T<S> shin_com = k.knee + shin_com_rel;

  // Column 0 is the guide: every point moves with z_base.
  auto femur_point_jacobian = [&](const Vec2T<S>& d, Mat23T<S>& J) {
    J.col(0) = Vec2T<S>(S(0), S(1));
    J.col(1) = S(m.s_hip) * d;
    J.col(2).setZero();
  };
  auto shin_point_jacobian = [&](const Vec2T<S>& d, Mat23T<S>& J) {
    J.col(0) = Vec2T<S>(S(0), S(1));
    J.col(1) = S(m.s_hip) * (dknee + d);
    J.col(2) = S(m.s_knee) * d;
  };
  Mat23T<S> Jf, Js, Jb;
  femur_point_jacobian(dknee, k.J_knee);
  shin_point_jacobian(dtip, k.J_tip);
  femur_point_jacobian(dfemur_com, Jf);
  shin_point_jacobian(dshin_com, Js);
  Jb << S(0), S(0), S(0), S(1), S(0), S(0);

  // For a point r fixed in a body of pitch rate w, d^2/dt^2 rotate(a, r) = -w^2 rotate(a, r)
  // when the pitch acceleration is zero: that is Jdot v.
  const Vec2T<S> knee_acc = -(w1 * w1) * knee_rel;
  k.Jdot_v_tip = knee_acc - (w2 * w2) * tip_rel;
  const Vec2T<S> femur_com_acc = -(w1 * w1) * rotate<S>(a1, m.com_femur);
  const Vec2T<S> shin_com_acc = knee_acc - (w2 * w2) * shin_com_rel;

  const Vec2T<S> base_com = origin + m.com_base.template cast<S>();
  // Mass fractions as S: nested AutoDiff types do not mix with double in products.
  const S fb(m.m_base / m.total_mass_kg), ff(m.m_femur / m.total_mass_kg), fs(m.m_shin / m.total_mass_kg);
  k.com = fb * base_com + ff * femur_com + fs * shin_com;
  k.J_com = fb * Jb + ff * Jf + fs * Js;
  k.Jdot_v_com = ff * femur_com_acc + fs * shin_com_acc;
  if (J_femur) *J_femur = Jf;
  if (J_shin) *J_shin = Js;
}

/// Kinematics, B(q) and h(q, v) into `d`.
template <class S>
void compute_dynamics_terms(const Model& m, const Vec3T<S>& q, const Vec3T<S>& v, DataTpl<S>& d) {
  Mat23T<S> Jf, Js;
  forward_kinematics<S>(m, q, v, d.kin, &Jf, &Js);
  Mat23T<S> Jb;
  Jb << S(0), S(0), S(0), S(1), S(0), S(0);
  // Pitch Jacobians of femur and shin: rows of the angular velocity about y.
  const Vec3T<S> Jw_f(S(0), S(m.s_hip), S(0));
  const Vec3T<S> Jw_s(S(0), S(m.s_hip), S(m.s_knee));
  d.B = S(m.m_base) * Jb.transpose() * Jb + S(m.m_femur) * Jf.transpose() * Jf + S(m.m_shin) * Js.transpose() * Js +
        S(m.iyy_femur) * Jw_f * Jw_f.transpose() + S(m.iyy_shin) * Jw_s * Jw_s.transpose();
  if (m.options.rotor_inertia_in_mass_matrix) {
    d.B(1, 1) += m.reflected_rotor_inertia[0];
    d.B(2, 2) += m.reflected_rotor_inertia[1];
  }
  // Velocity-product accelerations of each CoM (planar bodies have no gyroscopic term).
  const S a1 = S(m.s_hip) * q[1];
  const S a2 = a1 + S(m.s_knee) * q[2];
  const S w1 = S(m.s_hip) * v[1];
  const S w2 = w1 + S(m.s_knee) * v[2];
  const Vec2T<S> knee_acc = -(w1 * w1) * detail::rotate<S>(a1, m.knee_in_femur);
  const Vec2T<S> femur_acc = -(w1 * w1) * detail::rotate<S>(a1, m.com_femur);
  const Vec2T<S> shin_acc = knee_acc - (w2 * w2) * detail::rotate<S>(a2, m.com_shin);
  const Vec2T<S> up_g(S(0), S(m.gravity_mps2));
  d.h = S(m.m_femur) * Jf.transpose() * femur_acc + S(m.m_shin) * Js.transpose() * shin_acc +
        S(m.total_mass_kg) * d.kin.J_com.transpose() * up_g;
}

/// Flight: B a + h = tau (tau[0] is any force on the guide, normally 0).
template <class S>
void forward_dynamics_flight(const Model& m, const Vec3T<S>& q, const Vec3T<S>& v, const Vec3T<S>& tau, DataTpl<S>& d) {
  compute_dynamics_terms<S>(m, q, v, d);
  d.a = detail::spd_solve3<S, 1>(d.B, tau - d.h);
  d.contact_force.setZero();
  const Eigen::Matrix<S, 3, 2> Binv_Jt = detail::spd_solve3<S, 2>(d.B, d.kin.J_tip.transpose());
  d.tip_inverse_inertia = d.kin.J_tip * Binv_Jt;
}

/// Stance with the tip held: B a + h = tau + J^T f, J a + Jdot v = 0. Gives a and the
/// ground force f on the tip.
template <class S>
void forward_dynamics_stance(const Model& m, const Vec3T<S>& q, const Vec3T<S>& v, const Vec3T<S>& tau, DataTpl<S>& d) {
  compute_dynamics_terms<S>(m, q, v, d);
  const Vec3T<S> a_free = detail::spd_solve3<S, 1>(d.B, tau - d.h);
  const Eigen::Matrix<S, 3, 2> Binv_Jt = detail::spd_solve3<S, 2>(d.B, d.kin.J_tip.transpose());
  d.tip_inverse_inertia = d.kin.J_tip * Binv_Jt;
  d.contact_force = detail::inverse2<S>(d.tip_inverse_inertia) * (-d.kin.Jdot_v_tip - d.kin.J_tip * a_free);
  d.a = a_free + Binv_Jt * d.contact_force;
}

/// Sliding stance: the tip stays on the ground (normal acceleration zero) and slides
/// with tangential velocity sign `slip_sign`; Coulomb friction on the cone's edge
/// opposes it: f = f_n (-slip_sign mu, 1). Gives a and f.
template <class S>
void forward_dynamics_sliding(const Model& m, const Vec3T<S>& q, const Vec3T<S>& v, const Vec3T<S>& tau,
                              double friction_coefficient, double slip_sign, DataTpl<S>& d) {
  compute_dynamics_terms<S>(m, q, v, d);
  const Vec3T<S> a_free = detail::spd_solve3<S, 1>(d.B, tau - d.h);
  const Eigen::Matrix<S, 3, 2> Binv_Jt = detail::spd_solve3<S, 2>(d.B, d.kin.J_tip.transpose());
  d.tip_inverse_inertia = d.kin.J_tip * Binv_Jt;
  const Vec2T<S> dir(S(-slip_sign * friction_coefficient), S(1));
  const S normal_gain = d.tip_inverse_inertia.row(1).dot(dir);
  const S f_n = -(d.kin.J_tip.row(1).dot(a_free) + d.kin.Jdot_v_tip[1]) / normal_gain;
  d.contact_force = f_n * dir;
  d.a = a_free + Binv_Jt * d.contact_force;
}

/// Inverse dynamics: the generalised force that produces `a` under tip force `f`:
/// tau = B a + h - J_tip^T f. tau[0] is what the guide would have to push.
template <class S>
Vec3T<S> inverse_dynamics(const Model& m, const Vec3T<S>& q, const Vec3T<S>& v, const Vec3T<S>& a, const Vec2T<S>& f,
                          DataTpl<S>& d) {
  compute_dynamics_terms<S>(m, q, v, d);
  return d.B * a + d.h - d.kin.J_tip.transpose() * f;
}

/// Kinetic energy 0.5 v^T B v (B as the model's options say).
double kinetic_energy(const Model& m, const Vec3& q, const Vec3& v);
/// Potential energy M g z_com.
double potential_energy(const Model& m, const Vec3& q);

}  // namespace springbok::model
