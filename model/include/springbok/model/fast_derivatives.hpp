#pragma once
// Fast exact first and second derivatives of the forward dynamics, from the closed-form
// terms of leg_terms.hpp: the derivatives of the solve K s = r (K = B in flight, the
// contact KKT matrix [B J^T; J 0] in stance) by the implicit-function rule, the
// second-order adjoint for the Hessian of a weighted sum of outputs:
//   s_j = K^-1 (r_j - K_j s),  nu = K^-1 mu,
//   d^2 (mu . s) / dx_i dx_j = nu . (r_ij - K_ij s) - nu . K_i s_j - nu . K_j s_i.
// Exact to rounding, like derivatives.hpp's nested duals (the reference: tests and
// bench/model_bench compare the two), at a small multiple of the value's cost.
#include "springbok/model/derivatives.hpp"
#include "springbok/model/leg_terms.hpp"

namespace springbok::model {

using Mat9 = Eigen::Matrix<double, 9, 9>;

/// Forward dynamics with derivatives over x = [q, v, tau] (9 entries).
struct ForwardDynamicsSecondOrder {
  Vec3 a = Vec3::Zero();
  Vec2 contact_force = Vec2::Zero();         ///< zero in flight
  Eigen::Matrix<double, 5, 9> jacobian;      ///< rows [a, f], columns [q, v, tau]
  Mat9 weighted_hessian = Mat9::Zero();      ///< of w_a . a + w_f . f (when asked for)
};

/// From terms `t` at (q, v) (leg_terms) and the generalised force `tau`. With
/// `with_hessian` false only the values and the Jacobian.
void forward_dynamics_second_order(const LegTerms& t, ContactMode mode, const Vec3& tau, const Vec3& w_a,
                                   const Vec2& w_f, ForwardDynamicsSecondOrder& out, bool with_hessian = true);

/// The same from (q, v, tau): what bench/model_bench times against derivatives.hpp.
void forward_dynamics_second_order(const Model& m, const LegTermsParameters& p, ContactMode mode, const Vec3& q,
                                   const Vec3& v, const Vec3& tau, const Vec3& w_a, const Vec2& w_f,
                                   ForwardDynamicsSecondOrder& out, bool with_hessian = true);

}  // namespace springbok::model
