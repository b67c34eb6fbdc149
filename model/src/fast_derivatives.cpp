#include "springbok/model/fast_derivatives.hpp"

namespace springbok::model {

namespace {
constexpr int kX[4] = {1, 2, 4, 5};  // z = (q_hip, q_knee, v_hip, v_knee) in x = [q, v, tau]

// Entry (i, j) of K = B or [B J^T; J 0] with its derivatives; nullptr for the zero block.
const Term2* k_term(const LegTerms& t, int i, int j) {
  if (i < 3 && j < 3) return &t.b(i, j);
  if (i >= 3 && j < 3) return &t.J_tip[i - 3][j];
  if (i < 3 && j >= 3) return &t.J_tip[j - 3][i];
  return nullptr;
}
// Entry i of r = [tau - h, -Jdot v], less tau.
const Term2& r_term(const LegTerms& t, int i) { return i < 3 ? t.h[i] : t.Jdot_v_tip[i - 3]; }

template <int NC>
Eigen::Matrix<double, NC, NC> k_derivative(const LegTerms& t, int k) {
  Eigen::Matrix<double, NC, NC> K;
  for (int i = 0; i < NC; ++i)
    for (int j = 0; j < NC; ++j) {
      const Term2* e = k_term(t, i, j);
      K(i, j) = e ? (k < 0 ? e->v : e->d[k]) : 0.0;
    }
  return K;
}
}  // namespace

void ForwardDynamicsPoint::compute(const Model& m, const LegTermsParameters& p, ContactMode mode, const Vec3& q,
                                   const Vec3& v, const Vec3& tau, bool second_order) {
  leg_terms(m, p, q, v, own_terms_, second_order);
  terms_ = &own_terms_;
  mode_ = mode;
  if (mode == ContactMode::kStance)
    solve<5>(tau);
  else
    solve<3>(tau);
}

void ForwardDynamicsPoint::compute(const LegTerms& t, ContactMode mode, const Vec3& tau) {
  terms_ = &t;
  mode_ = mode;
  if (mode == ContactMode::kStance)
    solve<5>(tau);
  else
    solve<3>(tau);
}

template <int NC>
void ForwardDynamicsPoint::solve(const Vec3& tau) {
  const LegTerms& t = *terms_;
  Eigen::Matrix<double, NC, 1> r;
  Eigen::Matrix<double, NC, 9> rhs = Eigen::Matrix<double, NC, 9>::Zero();
  for (int i = 0; i < NC; ++i) {
    r[i] = (i < 3 ? tau[i] : 0.0) - r_term(t, i).v;
    for (int a = 0; a < 4; ++a) rhs(i, kX[a]) = -r_term(t, i).d[a];
    if (i < 3) rhs(i, 6 + i) = 1.0;
  }
  auto& lu = [&]() -> auto& {
    if constexpr (NC == 5) return lu5_;
    else return lu3_;
  }();
  lu.compute(k_derivative<NC>(t, -1));
  const Eigen::Matrix<double, NC, 1> s = lu.solve(r);
  for (int k = 0; k < 2; ++k) rhs.col(kX[k]) -= k_derivative<NC>(t, k) * s;
  const Eigen::Matrix<double, NC, 9> s_x = lu.solve(rhs);
  s_.setZero();
  s_x_.setZero();
  s_.template head<NC>() = s;
  s_x_.template topRows<NC>() = s_x;
  a = s.template head<3>();
  jacobian.template topRows<3>() = s_x.template topRows<3>();
  if constexpr (NC == 5) {
    contact_force = -s.template tail<2>();
    jacobian.template bottomRows<2>() = -s_x.template bottomRows<2>();
  } else {
    contact_force.setZero();
    jacobian.template bottomRows<2>().setZero();
  }
}

Mat9 ForwardDynamicsPoint::weighted_hessian(const Vec3& w_a, const Vec2& w_f) const {
  return mode_ == ContactMode::kStance ? hessian<5>(w_a, w_f) : hessian<3>(w_a, w_f);
}

template <int NC>
Mat9 ForwardDynamicsPoint::hessian(const Vec3& w_a, const Vec2& w_f) const {
  const LegTerms& t = *terms_;
  Eigen::Matrix<double, NC, 1> mu;
  mu.template head<3>() = w_a;
  if constexpr (NC == 5) mu.template tail<2>() = -w_f;  // s holds -f
  const auto& lu = [&]() -> const auto& {
    if constexpr (NC == 5) return lu5_;
    else return lu3_;
  }();
  const Eigen::Matrix<double, NC, 1> nu = lu.solve(mu);
  Mat9 H = Mat9::Zero();
  for (int a = 0; a < 4; ++a)
    for (int b = 0; b <= a; ++b) {
      double value = 0.0;  // nu . (r_ab - K_ab s)
      for (int i = 0; i < NC; ++i) {
        value -= nu[i] * r_term(t, i).second(a, b);
        if (a < 2)
          for (int j = 0; j < NC; ++j)
            if (const Term2* e = k_term(t, i, j)) value -= nu[i] * e->second(a, b) * s_[j];
      }
      H(kX[a], kX[b]) = H(kX[b], kX[a]) = value;
    }
  for (int k = 0; k < 2; ++k) {  // - nu . K_i s_j - nu . K_j s_i
    const Eigen::Matrix<double, 9, 1> m =
        s_x_.template topRows<NC>().transpose() * (k_derivative<NC>(t, k) * nu);
    H.row(kX[k]) -= m.transpose();
    H.col(kX[k]) -= m;
  }
  return H;
}

void forward_dynamics_second_order(const Model& m, const LegTermsParameters& p, ContactMode mode, const Vec3& q,
                                   const Vec3& v, const Vec3& tau, const Vec3& w_a, const Vec2& w_f,
                                   ForwardDynamicsSecondOrder& out, bool with_hessian) {
  ForwardDynamicsPoint point;
  point.compute(m, p, mode, q, v, tau, with_hessian);
  out.a = point.a;
  out.contact_force = point.contact_force;
  out.jacobian = point.jacobian;
  if (with_hessian) out.weighted_hessian = point.weighted_hessian(w_a, w_f);
}

}  // namespace springbok::model
