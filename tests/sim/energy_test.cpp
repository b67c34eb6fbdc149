// Energy: conservation without losses, and the full balance with them.
#include <cmath>

#include <gtest/gtest.h>

#include "sim_test_util.hpp"

namespace springbok {
namespace {

using simtest::sim_config;

/// Mechanical energy of the log rows just before and just after event `k`.
std::pair<double, double> energy_around(const sim::RunResult& r, int k) {
  double before = NAN, after = NAN;
  for (const sim::LogRow& w : r.log) {
    if (w.event != k) continue;
    if (std::isnan(before))
      before = w.mechanical_energy_j;
    else
      after = w.mechanical_energy_j;
  }
  return {before, after};
}

// No friction, no resistance, no gains: the drives deliver no torque, so flight and
// stance (tip held: the ground force does no work) conserve kinetic + potential
// energy (rotor inertia included). The tolerance: CVODE keeps each step's local
// error below rtol |y| + atol = 1e-10 relative; over the ~1e3-1e4 steps of a run
// the global error in the state is ~1e-8 relative at worst, which on energy terms of
// ~100 J (M g z) is ~1e-6 J. We ask 1e-7 of the total energy scale (M g z_hip(0),
// about 145 J): 1.5e-5 J, the integrator's tolerance expressed in joules with
// margin for error accumulation, not a loosened bound.
TEST(Energy, ConservedInFlightAndStanceWithoutLosses) {
  sim::LegSimulator simulator(simtest::lossless_leg(), sim_config());
  sim::DropSpec spec = simtest::must_show_drop();
  spec.kp_nm_per_rad = {0, 0};
  spec.kd_nm_s_per_rad = {0, 0};
  spec.duration_s = 0.8;
  const sim::RunResult r = sim::run_drop(simulator, spec, {.stop_when_settled = false});
  const model::Model& m = simulator.model();
  const double scale = m.total_mass_kg * m.gravity_mps2 * sim::drop_initial_state(m, spec).q[0];
  const double tol = 1e-7 * scale;

  ASSERT_FALSE(r.events.empty());
  ASSERT_EQ(r.events[0].kind, sim::EventKind::kTouchdown);
  const auto [e_minus, e_plus] = energy_around(r, 0);
  EXPECT_NEAR(e_minus, r.initial_mechanical_energy_j, tol) << "flight";
  EXPECT_NEAR(e_minus - e_plus, r.events[0].energy_lost_j, 1e-9 * scale) << "the impact removes what the map says";
  // Stance until the run ends (the leg folds until the knee reaches the ground).
  double e_last_stance = NAN;
  for (const sim::LogRow& w : r.log)
    if (w.phase == sim::Phase::kStick) e_last_stance = w.mechanical_energy_j;
  EXPECT_NEAR(e_last_stance, e_plus, tol) << "stance";
  EXPECT_GT(r.end_time_s, r.events[0].time_s + 0.05) << "stance must last to be a test";
  EXPECT_NEAR(r.energy.battery_net_j, 0.0, 1e-12);
  EXPECT_NEAR(r.energy.regen_j, 0.0, 1e-12);
}

// A lossless drive with a stiffness is a spring that stores its energy in the
// battery: kinetic + potential + net battery energy is constant between impacts.
TEST(Energy, LosslessDriveExchangesEnergyWithTheBatteryOnly) {
  sim::LegSimulator simulator(simtest::lossless_leg(), sim_config());
  sim::DropSpec spec = simtest::must_show_drop();
  spec.kd_nm_s_per_rad = {0, 0};
  spec.duration_s = 0.8;
  const sim::RunResult r = sim::run_drop(simulator, spec, {.stop_when_settled = false});
  const model::Model& m = simulator.model();
  const double scale = m.total_mass_kg * m.gravity_mps2 * sim::drop_initial_state(m, spec).q[0];
  double impact = 0;
  double worst = 0;
  for (const sim::LogRow& w : r.log) {
    impact = w.energy.impact_loss_j;
    // The leg bounces and slips (kd = 0): sliding friction at the tip is the one
    // dissipation left, the ground's (negative) work.
    const double total =
        w.mechanical_energy_j + w.energy.battery_net_j + impact + w.energy.projection_loss_j - w.energy.contact_work_j;
    worst = std::max(worst, std::abs(total - r.initial_mechanical_energy_j));
  }
  EXPECT_LT(worst, 1e-7 * scale);  // as above: the integrator tolerance in joules
  EXPECT_GT(r.energy.regen_j, 0.0);
  EXPECT_NE(r.first(sim::EventKind::kLiftoff), nullptr) << "the undamped leg should bounce";
}

// With every loss on, the energy balance closes:
//   E_mech(0) - E_mech(T) = net battery energy + copper + friction + impact loss
//                           - work of the ground (zero when the tip sticks)
//                           + kinetic energy removed by stance projections
// (the "regenerated" in the balance is the net battery energy: the
// regenerated energy minus what the drives drew). Each term is an exact integral
// of the same right-hand side, so the balance holds to the integrator tolerance
// (1e-10 relative per step), far inside the 1e-6 asked.
TEST(Energy, BalanceClosesWithLosses) {
  sim::LegSimulator simulator(simtest::leg(), sim_config());
  for (const sim::DropCase& c : sim::fig6_cases(0.5, 2.0)) {
    const sim::RunResult r = sim::run_drop(simulator, c.spec);
    const double loss = r.initial_mechanical_energy_j - r.final_mechanical_energy_j;
    const sim::EnergyLedger& e = r.energy;
    const double accounted =
        e.battery_net_j + e.copper_j + e.friction_j - e.contact_work_j + e.impact_loss_j + e.projection_loss_j;
    EXPECT_GT(loss, 1.0) << c.name;
    EXPECT_NEAR(accounted / loss, 1.0, 1e-6) << c.name;
    EXPECT_GE(e.regen_j, e.battery_net_j) << c.name;
  }
}

TEST(Energy, MustShowDropRegenerates) {
  sim::LegSimulator simulator(simtest::leg(), sim_config());
  const sim::RunResult r = sim::run_drop(simulator, simtest::must_show_drop());
  EXPECT_GT(r.energy.regen_j, 0.0);
  // The bus voltage rises above the open-circuit voltage while regenerating.
  double v_max = 0;
  for (const sim::LogRow& w : r.log) v_max = std::max(v_max, w.bus_voltage_v);
  EXPECT_GT(v_max, simtest::leg().battery.nominal_voltage_v);
}

}  // namespace
}  // namespace springbok
