// Free fall and touchdown against the closed form; the impact against model/'s maps.
#include <cmath>

#include <gtest/gtest.h>

#include "sim_test_util.hpp"
#include "springbok/model/impact.hpp"

namespace springbok {
namespace {

using simtest::leg;
using simtest::sim_config;

// In flight with the joints at their set points and at rest, the drives command
// zero torque and every body falls with g: z_tip(t) = h - g t^2 / 2 exactly, a
// polynomial of degree 2 that the Adams method integrates without truncation error.
// What remains is the root finder's location of the crossing: CVODE refines it to
// about 100 ulp of t (~1e-14 s), and round-off in the state (~1e-15 m at 3 m/s).
// So 1e-9 s and 1e-8 relative are met with orders of magnitude to spare; they are
// the requirements, not fitted to the result.
TEST(FreeFall, TouchdownTimeAndImpactVelocityMatchClosedForm) {
  sim::LegSimulator simulator(leg(), sim_config());
  for (double h : {0.05, 0.5, 1.3}) {
    for (const auto& q : {std::array<double, 2>{0.6, 0.6}, std::array<double, 2>{1.2, 1.2}, std::array<double, 2>{0.0, 0.0}}) {
      sim::DropSpec spec = simtest::must_show_drop();
      spec.height_m = h;
      spec.q_landing_rad = q;
      spec.duration_s = std::sqrt(2 * h / leg().gravity_mps2) + 0.01;
      const sim::RunResult r = sim::run_drop(simulator, spec);
      const sim::DropSummary s = sim::summarize_drop(simulator.model(), spec, r);
      ASSERT_TRUE(r.first(sim::EventKind::kTouchdown)) << "h " << h;
      EXPECT_NEAR(s.touchdown_time_s, std::sqrt(2 * h / leg().gravity_mps2), 1e-9) << "h " << h;
      const double v = std::sqrt(2 * leg().gravity_mps2 * h);
      EXPECT_NEAR(s.impact_velocity_mps / v, 1.0, 1e-8) << "h " << h;
    }
  }
}

// The touchdown map applied by the simulator equals model/'s map applied by hand to
// the closed-form pre-impact state, for each of the three maps. The pre-impact state
// agrees to ~1e-14 (above), and the maps are smooth in it, hence 1e-10.
TEST(FreeFall, ImpactEqualsModelMapAppliedByHand) {
  for (auto map : {sim::ImpactMap::kCoulomb, sim::ImpactMap::kSticking, sim::ImpactMap::kVerticalImpulse}) {
    sim::SimConfig cfg = sim_config();
    cfg.contact.impact_map = map;
    sim::LegSimulator simulator(leg(), cfg);
    sim::DropSpec spec = simtest::must_show_drop();
    spec.duration_s = 0.33;
    const sim::RunResult r = sim::run_drop(simulator, spec);
    const sim::Event* td = r.first(sim::EventKind::kTouchdown);
    ASSERT_TRUE(td);
    const model::Model& m = simulator.model();
    const sim::LegState s0 = sim::drop_initial_state(m, spec);
    const model::Vec3 q(s0.q[0] - spec.height_m, spec.q_landing_rad[0], spec.q_landing_rad[1]);
    const model::Vec3 v(-std::sqrt(2 * m.gravity_mps2 * spec.height_m), 0, 0);
    const model::ImpactResult ir = map == sim::ImpactMap::kCoulomb    ? model::impact_coulomb(m, q, v, m.config.friction_coefficient)
                                   : map == sim::ImpactMap::kSticking ? model::impact_sticking(m, q, v)
                                                                      : model::impact_vertical_impulse(m, q, v);
    EXPECT_LT((td->v_plus - ir.v_plus).norm(), 1e-10 * v.norm()) << sim::to_string(map);
    EXPECT_LT((td->impulse_ns - ir.impulse_ns).norm(), 1e-10 * ir.impulse_ns.norm()) << sim::to_string(map);
    EXPECT_NEAR(td->energy_lost_j, ir.energy_lost_j, 1e-10 * ir.energy_lost_j) << sim::to_string(map);
    EXPECT_EQ(td->sliding, ir.sliding) << sim::to_string(map);
    EXPECT_NEAR(r.energy.impact_loss_j, ir.energy_lost_j, 1e-10 * ir.energy_lost_j);
  }
}

}  // namespace
}  // namespace springbok
