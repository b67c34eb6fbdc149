#pragma once
// The take-off stages' fast exact derivatives (TakeoffOcp's default path): the node
// quantities (inverse dynamics, currents, tip motion, the tracking ripple's contact
// force) from the closed-form terms of model/leg_terms.hpp by the chain rule and, for
// the ripple, the implicit-function rule of model/fast_derivatives.hpp; the transition
// (jerk and yank held) and the regularisation cost in closed form. The nested-dual
// passes of takeoff.cpp are the reference (tests compare the two).
#include "springbok/model/leg_terms.hpp"
#include "springbok/offline_opt/takeoff.hpp"

namespace springbok::offline_opt {

inline constexpr int kTakeoffNw = kTakeoffNx + kTakeoffNu + kTakeoffNp;

struct TakeoffStageDerivatives {
  /// Over the running stage's w = (x, u, p); the last stage's (x, p) are the first 11 and
  /// the last 2 of these columns.
  Eigen::Matrix<double, kTakeoffNw, 1> cost_gradient;
  Eigen::Matrix<double, kTakeoffNx, kTakeoffNw> dynamics_jacobian;  ///< of the scaled next state
  Eigen::Matrix<double, kNumNodeQuantities, kTakeoffNx> quantity_jacobian;
  Eigen::Matrix<double, kTakeoffNw, kTakeoffNw> hessian;
};

/// At the scaled stage values (u and the transition ignored when `last`), all in scaled
/// variables: the cost gradient, the scaled next state's Jacobian, the node quantities'
/// Jacobian and (with_hessian) the Hessian of cost_weight cost + dynamics_weights . next +
/// quantity_weights . quantities.
void takeoff_stage_derivatives(const model::Model& m, const model::LegTermsParameters& p, const TakeoffSettings& s,
                               bool stance, bool last, const Eigen::Matrix<double, kTakeoffNw, 1>& w_scaled,
                               double cost_weight, const Eigen::Matrix<double, kTakeoffNx, 1>& dynamics_weights,
                               const Eigen::Matrix<double, kNumNodeQuantities, 1>& quantity_weights,
                               bool with_hessian, TakeoffStageDerivatives& out);

}  // namespace springbok::offline_opt
