// A flight segment under a torque history against MuJoCo stepping the same MJCF.
#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>

#include "leg_mjcf.hpp"
#include "sim_test_util.hpp"
#include "springbok/model/actuator.hpp"

namespace springbok {
namespace {

// Feed-forward torques, held for each 1 ms tick, large enough to whirl the leg.
std::array<double, 2> torque_history(double t) {
  return {25.0 * std::sin(2 * M_PI * 3.0 * t) + 5.0, -18.0 * std::cos(2 * M_PI * 5.0 * t)};
}

// The shipped leg with viscous joint friction only: MuJoCo's joint damping is the
// same term (-K_fd qdot) and enters every RK4 stage, while the tanh static friction
// has no MuJoCo counterpart (its frictionloss is a constraint, not tanh).
model::LegConfig viscous_leg() {
  model::LegConfig c = simtest::leg();
  for (auto& a : c.actuators) a.static_friction_nm = 0;
  return c;
}

struct Trajectory {
  std::vector<model::Vec3> q, v;  // at every 1 ms tick
};

Trajectory run_mujoco(double dt, double duration, const sim::LegState& s0) {
  const model::LegConfig c = viscous_leg();
  testing::MujocoLeg mj(c, testing::MjcfOptions{.timestep_s = dt, .rotor_inertia_as_armature = true, .integrator = "RK4"});
  mjModel* m = mj.m();
  mjData* d = mj.d();
  for (int j = 0; j < 2; ++j) m->dof_damping[1 + j] = c.actuators[j].viscous_friction_nm_s_per_rad;
  for (int i = 0; i < 3; ++i) {
    d->qpos[i] = s0.q[i];
    d->qvel[i] = s0.v[i];
  }
  const model::Model lm = model::Model::from_config(c, {.rotor_inertia_in_mass_matrix = true});
  Trajectory tr;
  const int steps_per_tick = static_cast<int>(std::lround(1e-3 / dt));
  const int ticks = static_cast<int>(std::lround(duration * 1e3));
  for (int k = 0; k <= ticks; ++k) {
    tr.q.emplace_back(d->qpos[0], d->qpos[1], d->qpos[2]);
    tr.v.emplace_back(d->qvel[0], d->qvel[1], d->qvel[2]);
    if (k == ticks) break;
    const auto tau = torque_history(k * 1e-3);
    for (int j = 0; j < 2; ++j) {
      // The same drive: commanded torque -> i_q -> Kt i_q / eta (friction is MuJoCo's damping).
      const double iq = model::clamp_current(lm, j, model::current_for_torque(lm, j, tau[j], 0.0, 0.0));
      d->ctrl[j] = iq * c.actuators[j].kt_nm_per_a / c.actuators[j].eta();
    }
    for (int i = 0; i < steps_per_tick; ++i) mj_step(m, d);
  }
  return tr;
}

// MuJoCo's RK4 has global error O(dt^4); the torque is constant within each tick and
// the ticks fall on step boundaries, so nothing spoils the order. We compare at every
// tick over 0.3 s of a whirling flight:
//  (1) at the paper's 0.1 ms step the difference is below 1e-9 (m, rad and per
//      second). RK4's truncation error there is C dt^4 with C ~ 2e2 for this motion
//      (from (2)): ~2e-14; our side runs at rtol 1e-13; what remains (~3e-11
//      measured) is the round-off floor of both over 3000 steps. 1e-9 is what
//      MuJoCo's step allows with margin, and catches any modelling difference (a
//      wrong inertia, sign or friction term shows at 1e-4 and above).
//  (2) at 1 ms and 0.5 ms steps the difference is RK4's truncation error and falls
//      by ~16 when the step halves (measured ~13: the 0.5 ms error, ~1.5e-11, is
//      already near the floor): the leg, the drive and the friction agree and only
//      MuJoCo's step is left.
TEST(MujocoCrossCheck, FlightUnderTorqueHistoryAgrees) {
  // Our side at a tolerance far below MuJoCo's step error, so that what is compared
  // is MuJoCo's truncation error (at the shipped 1e-10 our global error is ~1e-8).
  sim::SimConfig cfg = simtest::sim_config();
  cfg.integrator.relative_tolerance = 1e-13;
  cfg.integrator.absolute_tolerance_si = 1e-14;
  sim::LegSimulator simulator(viscous_leg(), cfg);
  sim::LegState s0;
  s0.q = model::Vec3(3.0, 0.3, 0.5);
  s0.v = model::Vec3(0.5, 1.0, -2.0);
  sim::TorqueScheduleController ctrl(torque_history);
  const double duration = 0.3;
  const sim::RunResult r = simulator.run(s0, ctrl, duration, {.stop_when_settled = false});
  ASSERT_EQ(r.termination, sim::Termination::kDuration) << r.message;
  ASSERT_EQ(r.events.size(), 0u);
  ASSERT_EQ(r.log.size(), 301u);

  auto error = [&](double dt) {
    const Trajectory tr = run_mujoco(dt, duration, s0);
    double e = 0;
    for (std::size_t k = 0; k < tr.q.size(); ++k) {
      e = std::max(e, (tr.q[k] - r.log[k].q).cwiseAbs().maxCoeff());
      e = std::max(e, (tr.v[k] - r.log[k].v).cwiseAbs().maxCoeff());
    }
    return e;
  };
  const double e_fine = error(1e-4), e1 = error(1e-3), e2 = error(5e-4);
  std::printf("MuJoCo RK4 vs CVODE, max state difference over 0.3 s: %.3g (0.1 ms), %.3g (1 ms), %.3g (0.5 ms)\n",
              e_fine, e1, e2);
  EXPECT_LT(e_fine, 1e-9);
  EXPECT_GT(e1 / e2, 10.0) << "RK4 order 4: ratio 16 expected";
  EXPECT_LT(e1 / e2, 20.0) << "RK4 order 4: ratio 16 expected";
  // The leg really moved.
  EXPECT_GT(std::abs(r.log.back().q[1] - s0.q[1]), 0.1);
}

}  // namespace
}  // namespace springbok
