#include "springbok/model/derivatives.hpp"

namespace springbok::model {

namespace {
Eigen::Matrix<double, 9, 1> stack(const Vec3& q, const Vec3& v, const Vec3& tau) {
  Eigen::Matrix<double, 9, 1> x;
  x << q, v, tau;
  return x;
}
}  // namespace

void forward_dynamics_derivatives(const Model& m, ContactMode mode, const Vec3& q, const Vec3& v, const Vec3& tau,
                                  ForwardDynamicsDerivatives& out) {
  Eigen::Matrix<double, 5, 1> y;
  Eigen::Matrix<double, 5, 9> J;
  ad::jacobian<5, 9>([&](const auto& x) { return forward_dynamics_outputs(m, mode, x); }, stack(q, v, tau), y, J);
  out.a = y.head<3>();
  out.contact_force = y.tail<2>();
  out.da_dq = J.block<3, 3>(0, 0);
  out.da_dv = J.block<3, 3>(0, 3);
  out.da_dtau = J.block<3, 3>(0, 6);
  out.df_dq = J.block<2, 3>(3, 0);
  out.df_dv = J.block<2, 3>(3, 3);
  out.df_dtau = J.block<2, 3>(3, 6);
}

Eigen::Matrix<double, 9, 9> forward_dynamics_weighted_hessian(const Model& m, ContactMode mode, const Vec3& q, const Vec3& v,
                                                              const Vec3& tau, const Vec3& w_a, const Vec2& w_f) {
  Eigen::Matrix<double, 5, 1> w;
  w << w_a, w_f;
  return ad::weighted_hessian<5, 9>([&](const auto& x) { return forward_dynamics_outputs(m, mode, x); },
                                    stack(q, v, tau), w);
}

}  // namespace springbok::model
