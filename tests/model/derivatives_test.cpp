// Exact (automatic) derivatives of the forward dynamics against central finite
// differences, and first-derivative consistency of the second derivatives.
#include <gtest/gtest.h>

#include "test_leg.hpp"

#include "springbok/model/derivatives.hpp"

namespace springbok::model {
namespace {

using Vec9 = Eigen::Matrix<double, 9, 1>;
using Vec5 = Eigen::Matrix<double, 5, 1>;

Model leg(bool rotor = false) { return testing::shipped_leg(rotor); }

Vec9 random_point(testing::RandomLegStates& gen) {
  Vec9 x;
  x << gen.q(), gen.v(), gen.tau();
  return x;
}

// Central differences have truncation error ~ h^2 f''' / 6 and rounding ~ eps f / h;
// with h = 1e-5 and outputs of order 1e2-1e3 (accelerations up to ~1e3 rad/s^2) both
// are ~1e-7 absolute, so 1e-6 relative to the largest entry separates a correct
// derivative from a wrong one (errors there are O(1)).
constexpr double kStep = 1e-5;
constexpr double kRelTol = 1e-6;

class DerivativesTest : public ::testing::TestWithParam<std::tuple<ContactMode, bool>> {};

TEST_P(DerivativesTest, JacobianMatchesCentralDifferences) {
  const auto [mode, rotor] = GetParam();
  const Model m = leg(rotor);
  testing::RandomLegStates gen(3);
  for (int trial = 0; trial < 20; ++trial) {
    const Vec9 x = random_point(gen);
    ForwardDynamicsDerivatives der;
    forward_dynamics_derivatives(m, mode, x.segment<3>(0), x.segment<3>(3), x.segment<3>(6), der);
    Eigen::Matrix<double, 5, 9> J_ad;
    J_ad << der.da_dq, der.da_dv, der.da_dtau, der.df_dq, der.df_dv, der.df_dtau;
    Eigen::Matrix<double, 5, 9> J_fd;
    for (int i = 0; i < 9; ++i) {
      Vec9 xp = x, xm = x;
      xp[i] += kStep;
      xm[i] -= kStep;
      J_fd.col(i) = (forward_dynamics_outputs<double>(m, mode, xp) - forward_dynamics_outputs<double>(m, mode, xm)) / (2 * kStep);
    }
    EXPECT_LE((J_ad - J_fd).cwiseAbs().maxCoeff(), kRelTol * std::max(1.0, J_fd.cwiseAbs().maxCoeff()))
        << "trial " << trial << "\nAD\n" << J_ad << "\nFD\n" << J_fd;
    const Vec5 y = forward_dynamics_outputs<double>(m, mode, x);
    // Same formulas on both paths, but Eigen vectorises the double path and not the
    // AutoDiff one, so sums round differently; the stance solve amplifies that by the
    // conditioning of J B^-1 J^T (up to ~1e4 in bent poses): 1e-10, not 1e-16.
    EXPECT_TRUE(der.a.isApprox(y.head<3>(), 1e-10));
  }
}

TEST_P(DerivativesTest, HessianMatchesDifferencesOfTheJacobian) {
  const auto [mode, rotor] = GetParam();
  const Model m = leg(rotor);
  testing::RandomLegStates gen(5);
  std::uniform_real_distribution<double> w(-1.0, 1.0);
  for (int trial = 0; trial < 10; ++trial) {
    const Vec9 x = random_point(gen);
    const Vec3 wa(w(gen.rng), w(gen.rng), w(gen.rng));
    const Vec2 wf(w(gen.rng), w(gen.rng));
    Vec5 wv;
    wv << wa, wf;
    const Eigen::Matrix<double, 9, 9> H = forward_dynamics_weighted_hessian(m, mode, x.segment<3>(0), x.segment<3>(3),
                                                                            x.segment<3>(6), wa, wf);
    EXPECT_LE((H - H.transpose()).cwiseAbs().maxCoeff(), 1e-9 * std::max(1.0, H.cwiseAbs().maxCoeff()));
    // Central differences of the exact gradient of w . y.
    auto gradient = [&](const Vec9& xx) {
      ForwardDynamicsDerivatives der;
      forward_dynamics_derivatives(m, mode, xx.segment<3>(0), xx.segment<3>(3), xx.segment<3>(6), der);
      Eigen::Matrix<double, 5, 9> J;
      J << der.da_dq, der.da_dv, der.da_dtau, der.df_dq, der.df_dv, der.df_dtau;
      return Vec9(J.transpose() * wv);
    };
    Eigen::Matrix<double, 9, 9> H_fd;
    for (int i = 0; i < 9; ++i) {
      Vec9 xp = x, xm = x;
      xp[i] += kStep;
      xm[i] -= kStep;
      H_fd.col(i) = (gradient(xp) - gradient(xm)) / (2 * kStep);
    }
    EXPECT_LE((H - H_fd).cwiseAbs().maxCoeff(), kRelTol * std::max(1.0, H_fd.cwiseAbs().maxCoeff())) << "trial " << trial;
  }
}

INSTANTIATE_TEST_SUITE_P(Modes, DerivativesTest,
                         ::testing::Combine(::testing::Values(ContactMode::kFlight, ContactMode::kStance),
                                            ::testing::Values(false, true)),
                         [](const auto& info) {
                           return std::string(std::get<0>(info.param) == ContactMode::kFlight ? "Flight" : "Stance") +
                                  (std::get<1>(info.param) ? "WithRotor" : "Paper");
                         });

// Kinematic Jacobians are the derivatives of the positions, and Jdot v is the
// derivative of J v along the motion.
TEST(KinematicsDerivatives, JacobiansAndJdotVMatchDifferences) {
  const Model m = leg(false);
  testing::RandomLegStates gen(11, 0.5);
  for (int trial = 0; trial < 20; ++trial) {
    const Vec3 q = gen.q(0.2), v = gen.v();
    Kinematics k, kp, km;
    forward_kinematics<double>(m, q, v, k);
    for (int i = 0; i < 3; ++i) {
      Vec3 qp = q, qm = q;
      qp[i] += kStep;
      qm[i] -= kStep;
      forward_kinematics<double>(m, qp, v, kp);
      forward_kinematics<double>(m, qm, v, km);
      EXPECT_LE(((kp.tip - km.tip) / (2 * kStep) - k.J_tip.col(i)).norm(), 1e-8);
      EXPECT_LE(((kp.com - km.com) / (2 * kStep) - k.J_com.col(i)).norm(), 1e-8);
      EXPECT_LE(((kp.knee - km.knee) / (2 * kStep) - k.J_knee.col(i)).norm(), 1e-8);
    }
    // d/dt (J(q) v) with v constant = Jdot v: differentiate along q + t v.
    forward_kinematics<double>(m, Vec3(q + kStep * v), v, kp);
    forward_kinematics<double>(m, Vec3(q - kStep * v), v, km);
    EXPECT_LE(((kp.J_tip * v - km.J_tip * v) / (2 * kStep) - k.Jdot_v_tip).norm(), 1e-6 * std::max(1.0, k.Jdot_v_tip.norm()));
    EXPECT_LE(((kp.J_com * v - km.J_com * v) / (2 * kStep) - k.Jdot_v_com).norm(), 1e-6 * std::max(1.0, k.Jdot_v_com.norm()));
  }
}

}  // namespace
}  // namespace springbok::model
