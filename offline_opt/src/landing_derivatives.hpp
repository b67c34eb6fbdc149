#pragma once
// The landing stages' fast exact derivatives (LandingOcp's default path): the closed-form
// stance dynamics of model/fast_derivatives.hpp through the closed loop, the RK4 step by
// its second-order adjoint (the Hessian is the sum over the four rate evaluations of
// D_i' (kappa_i . f)'' D_i, D_i the Jacobian of the i-th rate's argument, kappa_i the
// adjoint of its rate), the node quantities by the chain rule. The nested-dual pass of
// landing.cpp is the reference (tests compare the two).
#include "springbok/model/leg_terms.hpp"
#include "springbok/offline_opt/landing.hpp"

namespace springbok::offline_opt {

struct LandingStageDerivatives {
  Eigen::Matrix<double, kLandingNw, 1> cost_gradient;
  Eigen::Matrix<double, kLandingNx, kLandingNw> dynamics_jacobian;  ///< of the scaled next state
  Eigen::Matrix<double, kNumLandingQuantities, kLandingNw> quantity_jacobian;  ///< rows the stage uses
  Eigen::Matrix<double, kLandingNw, kLandingNw> hessian;
};

/// At scaled w of stage k: derivatives of the cost, the scaled next state (k < N) and the
/// node quantities, and (with_hessian) the Hessian of cost_weight cost + dynamics_weights .
/// next + quantity_weights . quantities, all in scaled variables.
void landing_stage_derivatives(const model::Model& m, const model::LegTermsParameters& p, const LandingSettings& s,
                               double impact_velocity_mps, int stage, const Eigen::Matrix<double, kLandingNw, 1>& w_scaled,
                               double cost_weight, const Eigen::Matrix<double, kLandingNx, 1>& dynamics_weights,
                               const Eigen::Matrix<double, kNumLandingQuantities, 1>& quantity_weights, bool with_hessian,
                               LandingStageDerivatives& out);

}  // namespace springbok::offline_opt

namespace springbok::offline_opt {

/// The smooth positive part 0.5 (x + sqrt(x^2 + eps^2)) of the regenerated power.
template <class S>
S smooth_positive_part(const S& x, double eps) {
  using std::sqrt;
  const S e(eps);
  return S(0.5) * (x + sqrt(x * x + e * e));
}

/// The sticking impact (eq. 22 with J v+ = 0) in the pose of `d` (B and J_tip filled):
/// impulse Lambda = -(J B^-1 J^T)^-1 J v-, v+ = v- + B^-1 J^T Lambda, and the kinetic
/// energy lost, for a fall at `impact_velocity_mps`.
template <class S>
void sticking_impact(const model::DataTpl<S>& d, double impact_velocity_mps, model::Vec3T<S>& v_plus,
                     model::Vec2T<S>& impulse, S& energy_lost) {
  model::Vec3T<S> v_minus;
  v_minus << S(-impact_velocity_mps), S(0.0), S(0.0);
  const Eigen::Matrix<S, 3, 2> Binv_Jt = model::detail::spd_solve3<S, 2>(d.B, d.kin.J_tip.transpose());
  const model::Mat2T<S> lambda_inv = d.kin.J_tip * Binv_Jt;
  impulse = -(model::detail::inverse2<S>(lambda_inv) * (d.kin.J_tip * v_minus));
  v_plus = v_minus + Binv_Jt * impulse;
  energy_lost = S(0.5) * (v_minus.dot(d.B * v_minus) - v_plus.dot(d.B * v_plus));
}

}  // namespace springbok::offline_opt
