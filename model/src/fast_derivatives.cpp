#include "springbok/model/fast_derivatives.hpp"

#include <Eigen/LU>

namespace springbok::model {

namespace {
constexpr int kX[4] = {1, 2, 4, 5};  // z = (q_hip, q_knee, v_hip, v_knee) in x = [q, v, tau]

// K s = r: K = B (NC = 3, flight) or [B J^T; J 0] with s = [a, -f] (NC = 5, stance).
template <int NC>
void solve_dynamics(const LegTerms& t, const Vec3& tau, const Vec3& w_a, const Vec2& w_f,
                    ForwardDynamicsSecondOrder& out, bool with_hessian) {
  using MatK = Eigen::Matrix<double, NC, NC>;
  using VecK = Eigen::Matrix<double, NC, 1>;
  // The entry (i, j) of K and of its derivatives in q_hip, q_knee.
  auto term = [&](int i, int j) -> const Term2* {
    if (i < 3 && j < 3) return &t.b(i, j);
    if (i >= 3 && j < 3) return &t.J_tip[i - 3][j];
    if (i < 3 && j >= 3) return &t.J_tip[j - 3][i];
    return nullptr;
  };
  MatK K, K_q[2];
  for (int i = 0; i < NC; ++i)
    for (int j = 0; j < NC; ++j) {
      const Term2* e = term(i, j);
      K(i, j) = e ? e->v : 0.0;
      for (int k = 0; k < 2; ++k) K_q[k](i, j) = e ? e->d[k] : 0.0;
    }
  // r = [tau - h, -Jdot v] and its derivatives.
  auto r_term = [&](int i) -> const Term2& { return i < 3 ? t.h[i] : t.Jdot_v_tip[i - 3]; };
  VecK r;
  Eigen::Matrix<double, NC, 9> rhs = Eigen::Matrix<double, NC, 9>::Zero();
  for (int i = 0; i < NC; ++i) {
    r[i] = (i < 3 ? tau[i] : 0.0) - r_term(i).v;
    for (int a = 0; a < 4; ++a) rhs(i, kX[a]) = -r_term(i).d[a];
    if (i < 3) rhs(i, 6 + i) = 1.0;
  }
  const Eigen::PartialPivLU<MatK> lu(K);
  const VecK s = lu.solve(r);
  for (int k = 0; k < 2; ++k) rhs.col(kX[k]) -= K_q[k] * s;
  const Eigen::Matrix<double, NC, 9> s_x = lu.solve(rhs);
  out.a = s.template head<3>();
  out.jacobian.template topRows<3>() = s_x.template topRows<3>();
  if constexpr (NC == 5) {
    out.contact_force = -s.template tail<2>();
    out.jacobian.template bottomRows<2>() = -s_x.template bottomRows<2>();
  } else {
    out.contact_force.setZero();
    out.jacobian.template bottomRows<2>().setZero();
  }
  if (!with_hessian) return;
  VecK mu;
  mu.template head<3>() = w_a;
  if constexpr (NC == 5) mu.template tail<2>() = -w_f;
  const VecK nu = lu.solve(mu);
  Mat9& H = out.weighted_hessian;
  H.setZero();
  for (int a = 0; a < 4; ++a)
    for (int b = 0; b <= a; ++b) {
      double value = 0.0;
      for (int i = 0; i < NC; ++i) {
        value -= nu[i] * r_term(i).second(a, b);
        if (a < 2)
          for (int j = 0; j < NC; ++j)
            if (const Term2* e = term(i, j)) value -= nu[i] * e->second(a, b) * s[j];
      }
      H(kX[a], kX[b]) = H(kX[b], kX[a]) = value;
    }
  for (int k = 0; k < 2; ++k) {
    const Eigen::Matrix<double, 9, 1> m = s_x.transpose() * (K_q[k] * nu);
    H.row(kX[k]) -= m.transpose();
    H.col(kX[k]) -= m;
  }
}
}  // namespace

void forward_dynamics_second_order(const LegTerms& t, ContactMode mode, const Vec3& tau, const Vec3& w_a,
                                   const Vec2& w_f, ForwardDynamicsSecondOrder& out, bool with_hessian) {
  if (mode == ContactMode::kStance)
    solve_dynamics<5>(t, tau, w_a, w_f, out, with_hessian);
  else
    solve_dynamics<3>(t, tau, w_a, w_f, out, with_hessian);
}

void forward_dynamics_second_order(const Model& m, const LegTermsParameters& p, ContactMode mode, const Vec3& q,
                                   const Vec3& v, const Vec3& tau, const Vec3& w_a, const Vec2& w_f,
                                   ForwardDynamicsSecondOrder& out, bool with_hessian) {
  LegTerms t;
  leg_terms(m, p, q, v, t, with_hessian);
  forward_dynamics_second_order(t, mode, tau, w_a, w_f, out, with_hessian);
}

}  // namespace springbok::model
