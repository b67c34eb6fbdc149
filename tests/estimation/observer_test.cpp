// The momentum observer's algebra on model/: its drift term against the dynamics, and
// its residual on exactly integrated motions with and without a known tip force.
#include <cstdio>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "springbok/estimation/base_estimator.hpp"
#include "springbok/estimation/contact_detector.hpp"
#include "springbok/estimation/energy_meter.hpp"
#include "springbok/estimation/momentum_observer.hpp"
#include "springbok/model/actuator.hpp"

namespace springbok::estimation {
namespace {

model::Model leg() {
  return model::Model::from_config(model::load_leg_config(SPRINGBOK_CONFIG_DIR "/awesome_leg.yaml"),
                                   model::ModelOptions{.rotor_inertia_in_mass_matrix = true});
}

// d/dt (B v) along the flight dynamics, by a central difference in time of a state
// advanced with the exact acceleration, must equal tau + (Bdot v - h).
TEST(MomentumObserver, DriftTermIsTheMomentumRateOfTheDynamics) {
  const model::Model m = leg();
  MomentumObserver obs(m, 100.0);
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> ang(-2.0, 2.0), vel(-10.0, 10.0), trq(-80.0, 80.0);
  model::Data d;
  for (int k = 0; k < 50; ++k) {
    const Vec3 q(0.5, ang(rng), ang(rng)), v(vel(rng) * 0.2, vel(rng), vel(rng)), tau(0.0, trq(rng), trq(rng));
    model::forward_dynamics_flight<double>(m, q, v, tau, d);
    const Vec3 a = d.a;
    const double h = 1e-6;  // the O(h^2) error of the difference is ~1e-10 of p's rate
    auto momentum = [&](double s) {
      const Vec3 qs = q + s * v + 0.5 * s * s * a, vs = v + s * a;
      model::compute_dynamics_terms<double>(m, qs, vs, d);
      return Vec3(d.B * vs);
    };
    const Vec3 rate = (momentum(h) - momentum(-h)) / (2 * h);
    const Vec3 predicted = tau + obs.momentum_drift(q, v);
    EXPECT_LT((rate - predicted).norm(), 1e-5 * (1.0 + rate.norm())) << k;
  }
}

// A stance motion integrated exactly (RK4 at 0.1 ms, sampled at 1 kHz) under known
// torques: the residual converges to J^T f of the dynamics; the guide row to f_z.
TEST(MomentumObserver, ResidualFollowsTheStanceGroundForce) {
  const model::Model m = leg();
  MomentumObserver obs(m, 300.0);
  model::Data d;
  Vec3 q(0, -0.9, -1.8), v = Vec3::Zero();
  model::forward_kinematics<double>(m, q, v, d.kin);
  q[0] = -d.kin.tip.y();
  // The static torques that hold the crouch (vertical ground force), plus a +-8 Nm wobble.
  model::compute_dynamics_terms<double>(m, q, v, d);
  const Vec3 hold(0.0, d.h[1] - d.kin.J_tip(1, 1) * d.h[0], d.h[2] - d.kin.J_tip(1, 2) * d.h[0]);
  auto torque = [&](double t) { return Vec3(hold + Vec3(0.0, 8.0 * std::sin(6 * t), -8.0 * std::sin(9 * t))); };
  auto accel = [&](const Vec3& qq, const Vec3& vv, double t) {
    model::forward_dynamics_stance<double>(m, qq, vv, torque(t), d);
    return Vec3(d.a);
  };
  const double dt = 1e-3;
  const int sub = 10;
  double worst_fz = 0;
  for (int k = 0; k <= 400; ++k) {
    const double t = k * dt;
    // The currents that make the torque at this speed (the model's actuator inverse).
    const Vec3 tau = torque(t);
    model::Vec2 iq;
    for (int j = 0; j < 2; ++j) iq[j] = model::current_for_torque<double>(m, j, tau[j + 1], v[j + 1], 0.0);
    obs.update(q, v, iq, dt);
    model::forward_dynamics_stance<double>(m, q, v, tau, d);
    if (k > 50) worst_fz = std::max(worst_fz, std::abs(obs.normal_force_from_guide_row_n() - d.contact_force.y()));
    for (int s = 0; s < sub; ++s) {  // RK4 to the next tick
      const double h = dt / sub, ts = t + s * h;
      const Vec3 a1 = accel(q, v, ts);
      const Vec3 a2 = accel(q + 0.5 * h * v, v + 0.5 * h * a1, ts + 0.5 * h);
      const Vec3 a3 = accel(q + 0.5 * h * (v + 0.5 * h * a1), v + 0.5 * h * a2, ts + 0.5 * h);
      const Vec3 a4 = accel(q + h * (v + 0.5 * h * a2), v + h * a3, ts + h);
      q += h * v + h * h / 6.0 * (a1 + a2 + a3);
      v += h / 6.0 * (a1 + 2 * a2 + 2 * a3 + a4);
    }
  }
  // After 50 ms (15 time constants) the residual lags the ~120 N force, which the
  // wobble moves at up to ~300 N/s, by ~1/K = 3.3 ms: ~1 N. 2 N bounds it.
  EXPECT_LT(worst_fz, 2.0);
  std::printf("worst |f_z error| %.3f N\n", worst_fz);
}

TEST(ContactDetector, HysteresisAndGates) {
  ContactDetector det(ContactDetectorConfig{60.0, 50.0});
  det.reset(true);
  EXPECT_EQ(det.update(55.0, false, true), ContactEdge::kNone);   // between the thresholds: stays
  EXPECT_EQ(det.update(45.0, false, false), ContactEdge::kNone);  // below release, gate shut
  EXPECT_FALSE(det.raw_contact());                                // the raw trigger released
  EXPECT_TRUE(det.contact());
  EXPECT_EQ(det.update(45.0, false, true), ContactEdge::kLiftoff);  // gate open: released
  EXPECT_EQ(det.update(58.0, true, false), ContactEdge::kNone);
  EXPECT_EQ(det.update(61.0, false, false), ContactEdge::kNone);
  EXPECT_EQ(det.update(61.0, true, false), ContactEdge::kTouchdown);
}

TEST(EnergyMeter, CountsOnlyRegeneration) {
  const model::Model m = leg();
  EnergyMeter meter(m);
  const auto& a = m.config.actuators[0];
  // Hip braking at 10 rad/s with -20 A (power into the battery), knee idle, 100 ticks,
  // under a pure feed-forward command that makes exactly that current.
  model::Vec2 q(0.0, 0.0);
  auto held = [&](double iq) {
    std::array<HeldCommand, 2> h{};
    h[0].torque_ff_nm = model::drive_reported_torque_nm(m, 0, iq);
    return h;
  };
  for (int k = 0; k <= 100; ++k) {
    meter.add(model::Vec2(-20.0, 0.0), q, 1e-3, held(-20.0));
    q[0] += 10.0 * 1e-3;
  }
  const double p = model::battery_power_w(a, -20.0, 0.0, 10.0);
  ASSERT_GT(p, 0);
  EXPECT_NEAR(meter.total_j(), p * 0.1, 1e-9 * p);
  // Motoring adds nothing.
  for (int k = 0; k < 100; ++k) {
    meter.add(model::Vec2(20.0, 0.0), q, 1e-3, held(20.0));
    q[0] += 10.0 * 1e-3;
  }
  // The first motoring tick blends from -20 A (the reading before) only through the
  // held command, which is +20 A: no regeneration at all.
  EXPECT_NEAR(meter.total_j(), p * 0.1, 1e-9 * p);
}

TEST(BaseEstimator, LiftoffVelocityFromPositionsThenBallistic) {
  const model::Model m = leg();
  const double g = m.gravity_mps2, dt = 1e-3;
  BaseEstimator b(m);
  // Two stance ticks extending the leg: the CoM rises by the kinematics alone.
  const model::Vec2 q1(-0.35, -0.7), q2(-0.33, -0.66), zero = model::Vec2::Zero();
  b.update_stance(0.0, q1, zero);
  const double z1 = b.com_height_m();
  b.update_stance(dt, q2, zero);
  const double z2 = b.com_height_m();
  ASSERT_GT(z2, z1);
  EXPECT_EQ(b.tip_height_m(), 0.0);
  // No ground force noted: the tip was sliding on little force, the flight starts at
  // the latest stance tick.
  b.start_flight(dt, 50.0);
  EXPECT_EQ(b.liftoff_time_s(), dt);
  const double v_lo = (z2 - z1) / dt - 0.5 * g * dt;
  const BallisticPrediction p = b.predict(q2);
  EXPECT_NEAR(p.apex_time_s, dt + v_lo / g, 1e-12);
  EXPECT_NEAR(p.apex_com_height_m, z2 + v_lo * v_lo / (2 * g), 1e-12);
  // The pose held, the tip comes back to the ground at the speed it left with.
  EXPECT_NEAR(p.impact_velocity_mps, std::sqrt(v_lo * v_lo), 1e-9);
  const double t = 0.05;
  b.update_flight(dt + t, q2, zero);
  EXPECT_NEAR(b.com_height_m(), z2 + v_lo * t - 0.5 * g * t * t, 1e-12);
  EXPECT_NEAR(b.com_velocity_mps(), v_lo - g * t, 1e-12);
  EXPECT_NEAR(b.tip_height_m(), v_lo * t - 0.5 * g * t * t, 1e-12);
}

// A detection late by the observer's lag: the flight starts at the last stance tick
// whose mean ground force was still above the release threshold, with that tick's
// velocity; the later "stance" ticks (tip already rising) are not used.
TEST(BaseEstimator, LiftoffBackdatedToTheLastTickWithTheForceOn) {
  const model::Model m = leg();
  const double g = m.gravity_mps2, dt = 1e-3;
  BaseEstimator b(m);
  const model::Vec2 zero = model::Vec2::Zero();
  const double forces_n[] = {300.0, 200.0, 120.0, 10.0, -150.0};  // true lift-off after the third
  std::vector<double> z;
  for (int k = 0; k < 5; ++k) {
    b.update_stance(k * dt, model::Vec2(-0.40 + 0.02 * k, -0.80 + 0.04 * k), zero);
    b.note_stance_force(forces_n[k]);
    z.push_back(b.com_height_m());
  }
  b.start_flight(4 * dt, 50.0);
  EXPECT_EQ(b.liftoff_time_s(), 2 * dt);
  const double v_lo = (z[2] - z[1]) / dt - 0.5 * g * dt;
  const BallisticPrediction p = b.predict(model::Vec2(-0.36, -0.72));
  EXPECT_NEAR(p.apex_time_s, 2 * dt + v_lo / g, 1e-12);
  EXPECT_NEAR(p.apex_com_height_m, z[2] + v_lo * v_lo / (2 * g), 1e-12);
  // No further back than kMaxBackdateTicks, and never across a flight.
  BaseEstimator c(m);
  for (int k = 0; k < 10; ++k) {
    c.update_stance(k * dt, model::Vec2(-0.40, -0.80), zero);
    c.note_stance_force(k == 0 ? 500.0 : 0.0);
  }
  c.start_flight(9 * dt, 50.0);
  EXPECT_EQ(c.liftoff_time_s(), 9 * dt);
  // A missed reply's extrapolated tick is neither the lift-off sample nor differenced:
  // the velocity spans it.
  BaseEstimator e(m);
  std::vector<double> ze;
  const double fe[] = {300.0, 250.0, 200.0, 120.0, 10.0};
  for (int k = 0; k < 5; ++k) {
    e.update_stance(k * dt, model::Vec2(-0.40 + 0.02 * k, -0.80 + 0.04 * k), zero, k != 1 && k != 3);
    e.note_stance_force(fe[k]);
    ze.push_back(e.com_height_m());
  }
  e.start_flight(4 * dt, 50.0);
  EXPECT_EQ(e.liftoff_time_s(), 2 * dt);
  const double ve = (ze[2] - ze[0]) / (2 * dt) - 0.5 * g * 2 * dt;
  EXPECT_NEAR(e.predict(model::Vec2(-0.36, -0.72)).apex_time_s, 2 * dt + ve / g, 1e-12);
}

}  // namespace
}  // namespace springbok::estimation
