#pragma once
// Exact first and second derivatives of the leg's forward dynamics, with respect to
// x = [q, v, tau] (9 entries), by automatic differentiation of the templated
// algorithms of leg_model.hpp.
#include "springbok/model/autodiff.hpp"
#include "springbok/model/leg_model.hpp"

namespace springbok::model {

enum class ContactMode { kFlight, kStance };

struct ForwardDynamicsDerivatives {
  Vec3 a = Vec3::Zero();
  Vec2 contact_force = Vec2::Zero();
  Mat3 da_dq, da_dv, da_dtau;
  Mat23 df_dq, df_dv, df_dtau;  ///< zero in flight
};

/// Outputs y = [a (3), f (2)] of forward dynamics as a function of x = [q, v, tau].
template <class S>
Eigen::Matrix<S, 5, 1> forward_dynamics_outputs(const Model& m, ContactMode mode, const Eigen::Matrix<S, 9, 1>& x) {
  DataTpl<S> d;
  const Vec3T<S> q = x.template segment<3>(0), v = x.template segment<3>(3), tau = x.template segment<3>(6);
  if (mode == ContactMode::kStance)
    forward_dynamics_stance<S>(m, q, v, tau, d);
  else
    forward_dynamics_flight<S>(m, q, v, tau, d);
  Eigen::Matrix<S, 5, 1> y;
  y << d.a, d.contact_force;
  return y;
}

void forward_dynamics_derivatives(const Model& m, ContactMode mode, const Vec3& q, const Vec3& v, const Vec3& tau,
                                  ForwardDynamicsDerivatives& out);

/// Hessian over x = [q, v, tau] of  w_a . a + w_f . f  (the second-order term a
/// Lagrangian gets from a dynamics constraint with multipliers w).
Eigen::Matrix<double, 9, 9> forward_dynamics_weighted_hessian(const Model& m, ContactMode mode, const Vec3& q, const Vec3& v,
                                                              const Vec3& tau, const Vec3& w_a, const Vec2& w_f);

}  // namespace springbok::model
