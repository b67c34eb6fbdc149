#pragma once
// Fast exact first and second derivatives of the forward dynamics, from the closed-form
// terms of leg_terms.hpp: the derivatives of the solve K s = r (K = B in flight, the
// contact KKT matrix [B J^T; J 0] in stance) by the implicit-function rule, the
// second-order adjoint for the Hessian of a weighted sum of outputs:
//   s_j = K^-1 (r_j - K_j s),  nu = K^-1 mu,
//   d^2 (mu . s) / dx_i dx_j = nu . (r_ij - K_ij s) - nu . K_i s_j - nu . K_j s_i.
// Exact to rounding, like derivatives.hpp's nested duals (the reference: tests and
// bench/model_bench compare the two), at a small multiple of the value's cost.
#include <Eigen/LU>

#include "springbok/model/derivatives.hpp"
#include "springbok/model/leg_terms.hpp"

namespace springbok::model {

using Mat9 = Eigen::Matrix<double, 9, 9>;

/// Forward dynamics at one point x = [q, v, tau] (9 entries): values and Jacobian at
/// once, the Hessian of any weighted sum of the outputs after (an integrator's adjoint
/// knows its weights only after the forward pass). Fixed sizes: nothing is allocated.
class ForwardDynamicsPoint {
 public:
  ForwardDynamicsPoint() = default;
  ForwardDynamicsPoint(const ForwardDynamicsPoint&) = delete;  // may point at its own terms
  ForwardDynamicsPoint& operator=(const ForwardDynamicsPoint&) = delete;
  /// `second_order` false: weighted_hessian may not be called.
  void compute(const Model& m, const LegTermsParameters& p, ContactMode mode, const Vec3& q, const Vec3& v,
               const Vec3& tau, bool second_order = true);
  /// The same from terms already computed at (q, v).
  void compute(const LegTerms& t, ContactMode mode, const Vec3& tau);

  Vec3 a = Vec3::Zero();
  Vec2 contact_force = Vec2::Zero();     ///< zero in flight
  Eigen::Matrix<double, 5, 9> jacobian;  ///< rows [a, f], columns [q, v, tau]
  /// Hessian over x of w_a . a + w_f . f.
  Mat9 weighted_hessian(const Vec3& w_a, const Vec2& w_f) const;
  const LegTerms& terms() const { return *terms_; }

 private:
  template <int NC>
  void solve(const Vec3& tau);
  template <int NC>
  Mat9 hessian(const Vec3& w_a, const Vec2& w_f) const;
  LegTerms own_terms_;
  const LegTerms* terms_ = &own_terms_;
  ContactMode mode_ = ContactMode::kFlight;
  Eigen::Matrix<double, 5, 1> s_;      ///< [a] or [a, -f]
  Eigen::Matrix<double, 5, 9> s_x_;    ///< its Jacobian
  Eigen::PartialPivLU<Mat3> lu3_;
  Eigen::PartialPivLU<Eigen::Matrix<double, 5, 5>> lu5_;
};

/// Values, Jacobian and the Hessian of w_a . a + w_f . f in one call (bench/model_bench
/// times it against derivatives.hpp).
struct ForwardDynamicsSecondOrder {
  Vec3 a = Vec3::Zero();
  Vec2 contact_force = Vec2::Zero();
  Eigen::Matrix<double, 5, 9> jacobian;
  Mat9 weighted_hessian = Mat9::Zero();  ///< when asked for
};
void forward_dynamics_second_order(const Model& m, const LegTermsParameters& p, ContactMode mode, const Vec3& q,
                                   const Vec3& v, const Vec3& tau, const Vec3& w_a, const Vec2& w_f,
                                   ForwardDynamicsSecondOrder& out, bool with_hessian = true);

}  // namespace springbok::model
