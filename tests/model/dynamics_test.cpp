// Internal consistency of the dynamics: forward vs inverse dynamics, the stance
// constraint, and the power balance (which checks the Coriolis terms independently
// of MuJoCo).
#include <gtest/gtest.h>

#include "test_leg.hpp"

#include "springbok/model/leg_model.hpp"

namespace springbok::model {
namespace {

Model leg(bool rotor = false) { return testing::shipped_leg(rotor); }

TEST(Dynamics, StanceForwardAndInverseDynamicsAgreeAndHoldTheTip) {
  const Model m = leg(true);
  testing::RandomLegStates gen(1);
  Data d;
  for (int trial = 0; trial < 100; ++trial) {
    const Vec3 q = gen.q(), v = gen.v(), tau = gen.tau();
    forward_dynamics_stance<double>(m, q, v, tau, d);
    const Vec3 a = d.a;
    const Vec2 f = d.contact_force;
    // The held tip does not accelerate: J a + Jdot v = 0.
    EXPECT_LE((d.kin.J_tip * a + d.kin.Jdot_v_tip).norm(), 1e-9 * std::max(1.0, a.norm()));
    const Vec3 tau_back = inverse_dynamics<double>(m, q, v, a, f, d);
    EXPECT_LE((tau_back - tau).norm(), 1e-9 * std::max(1.0, tau.norm())) << "trial " << trial;
  }
}

TEST(Dynamics, SlidingStanceKeepsTheTipOnTheGroundWithFrictionOnTheConeEdge) {
  const Model m = leg(true);
  testing::RandomLegStates gen(6);
  Data d;
  for (int trial = 0; trial < 100; ++trial) {
    const Vec3 q = gen.q(), v = gen.v(), tau = gen.tau();
    const double slip = trial % 2 ? 1.0 : -1.0;
    forward_dynamics_sliding<double>(m, q, v, tau, 0.6, slip, d);
    const Vec3 a = d.a;
    const Vec2 f = d.contact_force;
    EXPECT_NEAR(d.kin.J_tip.row(1).dot(a) + d.kin.Jdot_v_tip.y(), 0.0, 1e-9 * std::max(1.0, a.norm()));
    EXPECT_NEAR(f.x(), -slip * 0.6 * f.y(), 1e-12 * std::max(1.0, std::abs(f.y())));
    const Vec3 tau_back = inverse_dynamics<double>(m, q, v, a, f, d);
    EXPECT_LE((tau_back - tau).norm(), 1e-9 * std::max(1.0, tau.norm())) << "trial " << trial;
  }
}

TEST(Dynamics, FlightForwardAndInverseDynamicsAgree) {
  const Model m = leg(false);
  testing::RandomLegStates gen(2);
  Data d;
  for (int trial = 0; trial < 100; ++trial) {
    const Vec3 q = gen.q(), v = gen.v(), tau = gen.tau();
    forward_dynamics_flight<double>(m, q, v, tau, d);
    const Vec3 a = d.a;
    const Vec3 tau_back = inverse_dynamics<double>(m, q, v, a, Vec2::Zero().eval(), d);
    EXPECT_LE((tau_back - tau).norm(), 1e-9 * std::max(1.0, tau.norm()));
  }
}

// d/dt (kinetic + potential energy) = v . tau in flight. Evaluated by central
// differences along the exact trajectory's tangent (q + t v, v + t a): the error is
// O(dt^2) ~ 1e-8 relative for dt = 1e-5, while a wrong Coriolis term is O(1).
TEST(Dynamics, FlightPowerBalance) {
  for (bool rotor : {false, true}) {
    const Model m = leg(rotor);
    testing::RandomLegStates gen(9);
    Data d;
    const double dt = 1e-5;
    for (int trial = 0; trial < 50; ++trial) {
      const Vec3 q = gen.q(), v = gen.v(), tau = gen.tau();
      forward_dynamics_flight<double>(m, q, v, tau, d);
      auto energy = [&](double t) {
        const Vec3 qt = q + t * v, vt = v + t * d.a;
        return kinetic_energy(m, qt, vt) + potential_energy(m, qt);
      };
      const double dE = (energy(dt) - energy(-dt)) / (2 * dt);
      const double power = v.dot(tau);
      EXPECT_NEAR(dE, power, 1e-6 * std::max({1.0, std::abs(power), kinetic_energy(m, q, v)})) << "trial " << trial;
    }
  }
}

TEST(Dynamics, TheStraightLegHangsBelowTheHipAndTheMassesAddUp) {
  const Model m = leg(false);
  Kinematics k;
  forward_kinematics<double>(m, Vec3(0.8, 0.0, 0.0), Vec3::Zero(), k);
  EXPECT_NEAR(k.tip.y(), 0.8 - 0.751, 1e-15);
  EXPECT_NEAR(k.knee.y(), 0.8 - 0.300, 1e-15);
  EXPECT_NEAR(k.tip.x(), 0.0, 1e-15);
  Data d;
  compute_dynamics_terms<double>(m, Vec3(0.0, 0.4, -0.7), Vec3::Zero(), d);
  // The guide carries the whole leg: B_00 = total mass, h_0 = M g at rest.
  EXPECT_NEAR(d.B(0, 0), 12.0620, 1e-4);
  EXPECT_NEAR(d.h[0], m.total_mass_kg * 9.81, 1e-12);
}

}  // namespace
}  // namespace springbok::model
