// The leg model against MuJoCo 2.2.2 on the same leg (MJCF built from the same
// config): mass matrix, bias forces, tip position and Jacobian, CoM, at random states.
#include <gtest/gtest.h>

#include "leg_mjcf.hpp"
#include "test_leg.hpp"
#include "springbok/model/leg_model.hpp"

namespace springbok::model {
namespace {

// Both sides evaluate the same closed-form quantities in double precision: agreement
// is limited by rounding, ~1e-15 relative; 1e-9 leaves room for MuJoCo's different
// operation order while still catching any modelling difference (a wrong CoM offset
// or sign shows up at 1e-3 or worse).
constexpr double kRelTol = 1e-9;

class MujocoCrossCheck : public ::testing::TestWithParam<bool> {};

TEST_P(MujocoCrossCheck, DynamicsAndKinematicsAgreeAtRandomStates) {
  const bool rotor = GetParam();
  const Model model = testing::shipped_leg(rotor);
  testing::MujocoLeg mj(testing::shipped_leg_config(), testing::MjcfOptions{.rotor_inertia_as_armature = rotor});
  ASSERT_EQ(mj.m()->nv, 3);

  testing::RandomLegStates gen(42, 1.0);
  std::uniform_real_distribution<double> z(-0.5, 1.5);
  Data d;
  for (int trial = 0; trial < 200; ++trial) {
    const Vec3 q = gen.q(z(gen.rng)), v = gen.v();
    compute_dynamics_terms<double>(model, q, v, d);
    mj.forward(q.data(), v.data());
    double M[9];
    mj.full_mass_matrix(M);
    const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> B_mj(M);
    const Eigen::Map<const Vec3> h_mj(mj.d()->qfrc_bias);
    EXPECT_LE((d.B - B_mj).norm(), kRelTol * B_mj.norm()) << "trial " << trial << "\n" << d.B << "\n" << B_mj;
    EXPECT_LE((d.h - h_mj).norm(), kRelTol * std::max(1.0, h_mj.norm())) << "trial " << trial;

    const double* tip = mj.d()->site_xpos + 3 * mj.tip_site();
    EXPECT_NEAR(d.kin.tip.x(), tip[0], kRelTol);
    EXPECT_NEAR(d.kin.tip.y(), tip[2], kRelTol);
    double jacp[9];
    mj_jacSite(mj.m(), mj.d(), jacp, nullptr, mj.tip_site());
    for (int c = 0; c < 3; ++c) {
      EXPECT_NEAR(d.kin.J_tip(0, c), jacp[c], kRelTol);
      EXPECT_NEAR(d.kin.J_tip(1, c), jacp[6 + c], kRelTol);
    }
    const double* com = mj.d()->subtree_com + 3 * mj.base_body();
    EXPECT_NEAR(d.kin.com.x(), com[0], kRelTol);
    EXPECT_NEAR(d.kin.com.y(), com[2], kRelTol);
  }
}

INSTANTIATE_TEST_SUITE_P(RotorInertia, MujocoCrossCheck, ::testing::Values(false, true),
                         [](const auto& info) { return info.param ? "InMassMatrix" : "Paper"; });

// Forward dynamics in flight against MuJoCo's qacc under the same joint torques.
TEST(MujocoCrossCheck, FlightAccelerationMatchesQacc) {
  const Model model = testing::shipped_leg(true);
  testing::MujocoLeg mj(testing::shipped_leg_config(), testing::MjcfOptions{.rotor_inertia_as_armature = true});
  testing::RandomLegStates gen(7);
  Data d;
  for (int trial = 0; trial < 100; ++trial) {
    const Vec3 q = gen.q(0.3), v = gen.v(), tau = gen.tau();
    forward_dynamics_flight<double>(model, q, v, tau, d);
    mj.forward(q.data(), v.data(), tau[1], tau[2]);
    const Eigen::Map<const Vec3> a_mj(mj.d()->qacc);
    EXPECT_LE((d.a - a_mj).norm(), kRelTol * std::max(1.0, a_mj.norm())) << "trial " << trial;
  }
}

// The comparison above must be able to fail: a 1 % error in one body's mass or a
// flipped knee axis in the reference shows up far above the tolerance.
TEST(MujocoCrossCheck, DetectsAModellingError) {
  const Model model = testing::shipped_leg();
  LegConfig heavier = testing::shipped_leg_config();
  heavier.femur.mass_kg *= 1.01;
  LegConfig flipped = testing::shipped_leg_config();
  flipped.joints[1].axis_sign = -flipped.joints[1].axis_sign;
  const Vec3 q(0.1, 0.7, 0.9), v(0.5, 3.0, -2.0);
  Data d;
  compute_dynamics_terms<double>(model, q, v, d);
  for (const LegConfig* wrong : {&heavier, &flipped}) {
    testing::MujocoLeg mj(*wrong);
    mj.forward(q.data(), v.data());
    double M[9];
    mj.full_mass_matrix(M);
    const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> B_mj(M);
    EXPECT_GT((d.B - B_mj).norm(), 1e3 * kRelTol * B_mj.norm());
  }
}

}  // namespace
}  // namespace springbok::model
