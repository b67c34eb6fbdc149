// The drive model (eqs. 2-4, 19) and the energy flow (eqs. 33-34).
#include <random>

#include <gtest/gtest.h>

#include "test_leg.hpp"

#include "springbok/model/actuator.hpp"
#include "springbok/model/autodiff.hpp"
#include "springbok/model/battery.hpp"

namespace springbok::model {
namespace {

Model leg(bool rotor = false) { return testing::shipped_leg(rotor); }

TEST(Actuator, TorqueCurrentTorqueRoundTrip) {
  for (bool rotor : {false, true}) {
    const Model m = leg(rotor);
    std::mt19937_64 rng(4);
    std::uniform_real_distribution<double> trq(-112, 112), vel(-20, 20), acc(-500, 500);
    for (int i = 0; i < 1000; ++i) {
      const int j = i % 2;
      const double tau = trq(rng), qd = vel(rng), qdd = acc(rng);
      const double iq = current_for_torque(m, j, tau, qd, qdd);
      EXPECT_NEAR(torque_for_current(m, j, iq, qd, qdd), tau, 1e-12 * 112);
    }
  }
}

// awesome_leg.md: 112 Nm at the link = 2.24 Nm at the motor = 49.8 A with Kt 0.045.
TEST(Actuator, PeakTorqueNeedsJustUnderThePeakCurrentAtRest) {
  const Model m = leg(false);
  EXPECT_NEAR(current_for_torque(m, 0, 112.0, 0.0, 0.0), 112.0 * 0.02 / 0.045, 1e-12);
  EXPECT_NEAR(current_for_torque(m, 0, 112.0, 0.0, 0.0), 49.8, 0.05);
  EXPECT_LT(current_for_torque(m, 0, 112.0, 0.0, 0.0), current_limit_a(m, 0));
  // Moving against friction or accelerating the rotor pushes it over the limit.
  EXPECT_GT(current_for_torque(m, 1, 112.0, 10.0, 0.0), current_limit_a(m, 1));
  EXPECT_GT(current_for_torque(m, 0, 112.0, 0.0, 50.0), current_limit_a(m, 0));
  EXPECT_DOUBLE_EQ(clamp_current(m, 0, 80.0), 50.0);
  EXPECT_DOUBLE_EQ(clamp_current(m, 0, -80.0), -50.0);
}

// The MIT reply's torque field: Kt i_q / eta, so 50 A reads 50 * 0.045 * 50 = 112.5 Nm
// (the protocol's I_MAX * KT * GR range), and at rest with no rotor acceleration it
// exceeds the link torque of the model by the friction the drive cannot see.
TEST(Actuator, ReportedTorqueIsTheElectromagneticTorqueThroughTheGear) {
  const Model m = leg(false);
  EXPECT_DOUBLE_EQ(drive_reported_torque_nm(m, 0, 50.0), 50.0 * 0.045 * 50.0);
  for (double iq : {-50.0, -3.2, 0.0, 17.5, 49.99})
    EXPECT_NEAR(current_from_reported_torque_a(m, 1, drive_reported_torque_nm(m, 1, iq)), iq, 1e-13 * 50);
  EXPECT_NEAR(drive_reported_torque_nm(m, 0, 20.0) - torque_for_current(m, 0, 20.0, 5.0, 0.0),
              friction_torque(m.config.actuators[0], 5.0), 1e-12);
}

TEST(Actuator, FrictionIsTheSmoothCoulombPlusViscousModel) {
  const Model m = leg(false);
  const ActuatorConfig& knee = m.config.actuators[1];
  EXPECT_DOUBLE_EQ(friction_torque(knee, 0.0), 0.0);
  EXPECT_NEAR(friction_torque(knee, 2.0), 10.72 * std::tanh(40.0) + 1.77 * 2.0, 1e-12);
  EXPECT_NEAR(friction_torque(knee, -2.0), -friction_torque(knee, 2.0), 1e-15);
}

// Second derivatives of the friction model stay finite at full speed (k v = 20 x 20 =
// 400: tanh's derivative 1/cosh^2 overflows there in nested AutoDiff) and are exact
// zeros past the plateau, where tanh is 1 to within 1e-17.
TEST(Actuator, FrictionDerivativesStayFiniteAtFullSpeed) {
  const ActuatorConfig knee = leg(false).config.actuators[1];
  for (double v : {-20.0, -0.5, 0.0, 0.01, 0.5, 19.3, 20.0}) {
    Eigen::Matrix<double, 1, 1> x(v), w(1.0);
    const Eigen::Matrix<double, 1, 1> H = ad::weighted_hessian<1, 1>(
        [&](const auto& xx) { return Eigen::Matrix<typename std::decay_t<decltype(xx)>::Scalar, 1, 1>(friction_torque(knee, xx[0])); },
        x, w);
    ASSERT_TRUE(std::isfinite(H(0, 0))) << v;
    const double z = 20.0 * v;
    const double exact = std::abs(z) > 20 ? 0.0 : 10.72 * 400.0 * (-2.0 * std::tanh(z) * (1 - std::tanh(z) * std::tanh(z)));
    EXPECT_NEAR(H(0, 0), exact, 1e-9 * std::max(1.0, std::abs(exact))) << v;
  }
}

TEST(Actuator, RotorInertiaCountedOnceWhicheverSideCarriesIt) {
  // With the rotor inside B, a joint accelerating at qdd needs the drive torque
  // (rigid torque + Ir/eta^2 qdd); without, the link-side model adds it itself.
  const Model paper = leg(false), full = leg(true);
  const double qdd = 100.0, tau_rigid = 20.0;
  const double reflected = 6.6e-5 * 50.0 * 50.0;
  EXPECT_NEAR(current_for_torque(paper, 0, tau_rigid, 0.0, qdd),
              current_for_torque(full, 0, tau_rigid + reflected * qdd, 0.0, qdd), 1e-12);
}

TEST(Battery, PowerSignsAndMagnitudes) {
  const ActuatorConfig a = leg(false).config.actuators[0];
  // Holding still at 20 A: pure copper loss, drawn from the battery.
  EXPECT_NEAR(battery_power_w(a, 20.0, 0.0, 0.0), -1.5 * 0.09 * 400.0, 1e-12);
  // Braking (current against the motion) faster than the copper loss: regeneration.
  const double p = battery_power_w(a, -10.0, 0.0, 10.0);
  EXPECT_NEAR(p, -1.5 * 0.09 * 100.0 + 0.045 * 10.0 * 500.0, 1e-12);
  EXPECT_GT(p, 0.0);
  // Motoring draws power.
  EXPECT_LT(battery_power_w(a, 10.0, 0.0, 10.0), 0.0);
  // The inductive term: -1.5 L_q i di/dt.
  EXPECT_NEAR(battery_power_w(a, 10.0, 1000.0, 0.0) - battery_power_w(a, 10.0, 0.0, 0.0), -1.5 * 1.56e-4 * 1e4, 1e-12);
}

TEST(Battery, BusVoltageRisesWhenRegeneratingAndSagsWhenDrawing) {
  const BatteryConfig b = leg(false).config.battery;
  const BusState idle = bus_state(b, 0.0);
  EXPECT_DOUBLE_EQ(idle.voltage_v, 51.2);
  for (double p : {-3000.0, -500.0, 200.0, 1500.0}) {
    const BusState s = bus_state(b, p);
    EXPECT_NEAR(s.voltage_v * s.current_a, p, 1e-9 * std::abs(p));  // P = V I at the terminals
    EXPECT_NEAR(s.voltage_v, 51.2 + 0.04 * s.current_a, 1e-12);
    EXPECT_EQ(s.voltage_v > 51.2, p > 0);
  }
  EXPECT_TRUE(bus_state(b, -3000.0).feasible);
  EXPECT_FALSE(bus_state(b, -6000.0).feasible);  // > 100 A peak discharge
}

}  // namespace
}  // namespace springbok::model
