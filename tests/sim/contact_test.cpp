// Contact: the friction-cone impact, sliding stance, compliant contact versus rigid.
#include <cmath>
#include <cstdint>
#include <cstdio>

#include <gtest/gtest.h>

#include "sim_test_util.hpp"
#include "springbok/model/impact.hpp"

namespace springbok {
namespace {

using simtest::sim_config;

// The Coulomb impact sticks exactly when the sticking impulse lies inside the cone
// |p_t| <= mu p_n; otherwise the impulse lies on the cone's edge and the tip slides,
// and the simulator continues in the sliding stance.
TEST(Contact, CoulombImpactSticksOrSlidesAsTheConeSays) {
  for (const auto& q : {std::array<double, 2>{0.6, 0.6}, std::array<double, 2>{0.8, 0.4}, std::array<double, 2>{1.2, 1.2}}) {
    for (double mu : {0.02, 0.1, 0.3, 0.6, 1.0}) {
      model::LegConfig legc = simtest::leg();
      legc.friction_coefficient = mu;
      sim::LegSimulator simulator(legc, sim_config());
      sim::DropSpec spec = simtest::must_show_drop();
      spec.q_landing_rad = q;
      spec.duration_s = 0.35;
      const sim::RunResult r = sim::run_drop(simulator, spec);
      const sim::Event* td = r.first(sim::EventKind::kTouchdown);
      ASSERT_TRUE(td);
      const model::ImpactResult stick = model::impact_sticking(simulator.model(), td->q, td->v_minus);
      const bool inside = std::abs(stick.impulse_ns.x()) <= mu * stick.impulse_ns.y();
      EXPECT_EQ(td->sliding, !inside) << "mu " << mu << " q " << q[0] << "," << q[1];
      if (inside) {
        EXPECT_LT((td->impulse_ns - stick.impulse_ns).norm(), 1e-12 * stick.impulse_ns.norm());
        EXPECT_EQ(td->phase_after == sim::Phase::kStick || td->phase_after == sim::Phase::kSlide, true);
      } else {
        EXPECT_NEAR(std::abs(td->impulse_ns.x()), mu * td->impulse_ns.y(), 1e-12 * td->impulse_ns.y());
        EXPECT_EQ(td->phase_after, sim::Phase::kSlide);
      }
    }
  }
}

// While sliding, the ground force stays on the cone's edge, opposing the sliding
// velocity, and the tip stays on the ground.
TEST(Contact, SlidingStanceKeepsTheForceOnTheConeEdge) {
  model::LegConfig legc = simtest::leg();
  legc.friction_coefficient = 0.02;
  sim::LegSimulator simulator(legc, sim_config());
  sim::DropSpec spec = simtest::must_show_drop();
  spec.duration_s = 0.6;
  const sim::RunResult r = sim::run_drop(simulator, spec);
  int sliding_rows = 0;
  for (const sim::LogRow& w : r.log) {
    if (w.phase != sim::Phase::kSlide) continue;
    ++sliding_rows;
    EXPECT_NEAR(std::abs(w.contact_force_n.x()), 0.02 * w.contact_force_n.y(), 1e-9 * (1 + w.contact_force_n.y()));
    EXPECT_NEAR(w.tip_m.y(), 0.0, 1e-8);
  }
  EXPECT_GT(sliding_rows, 5);
  // Sliding friction dissipates: the ground's work on the tip is negative.
  EXPECT_LT(r.energy.contact_work_j, 0.0);
}

// The compliant contact (spring-damper, regularised friction, BDF) tends to the
// rigid result as the stiffness grows: the state 0.1 s after touchdown approaches
// the rigid run's. The penetration scales as M g / k and the contact transient as
// sqrt(M / k), so the error should shrink steadily with k. The damping ratio is the
// shipped one (5: plastic, no unloading, see config/sim.yaml): with zeta ~ 1 the
// clamped spring-damper rebounds and unloads the foot, which then slips, and it
// does NOT converge to the plastic, sticking rigid impact (we measured the error
// growing with k at zeta = 1).
TEST(Contact, CompliantContactConvergesToRigid) {
  sim::DropSpec spec = simtest::must_show_drop();
  const double t_td = std::sqrt(2 * spec.height_m / simtest::leg().gravity_mps2);
  spec.duration_s = 0.45;
  auto state_at = [&](const sim::RunResult& r, double t) {
    for (const sim::LogRow& w : r.log)
      if (w.event < 0 && std::abs(w.time_s - t) < 1e-9) return sim::LegState{w.q, w.v};
    ADD_FAILURE() << "no row at " << t;
    return sim::LegState{};
  };
  const double t_cmp = std::round((t_td + 0.1) * 1000) / 1000;
  sim::LegSimulator rigid(simtest::leg(), sim_config());
  const sim::LegState ref = state_at(sim::run_drop(rigid, spec), t_cmp);

  double prev = INFINITY;
  for (double k : {1e4, 1e5, 1e6, 1e7}) {
    sim::SimConfig cfg = sim_config();
    cfg.contact.model = sim::ContactModel::kCompliant;
    cfg.contact.compliant.stiffness_n_per_m = k;
    cfg.contact.compliant.friction_regularisation_velocity_mps = 1e-4;
    sim::LegSimulator soft(simtest::leg(), cfg);
    const sim::RunResult r = sim::run_drop(soft, spec);
    ASSERT_NE(r.termination, sim::Termination::kIntegratorFailure) << r.message;
    const sim::LegState s = state_at(r, t_cmp);
    const double err = (s.q - ref.q).norm();
    std::printf("compliant k %.0e N/m: |q - q_rigid| at touchdown + 0.1 s = %.3g\n", k, err);
    EXPECT_LT(err, 0.7 * prev) << "k " << k;
    prev = err;
  }
  // At k = 1e7 the static penetration M g / k is 1.2e-5 m: the state should differ
  // from the rigid one by a few penetrations, not more.
  const model::LegConfig& c = simtest::leg();
  const double mass = c.base.mass_kg + c.femur.mass_kg + c.shin.mass_kg;
  EXPECT_LT(prev, 8 * mass * c.gravity_mps2 / 1e7);
}

}  // namespace
}  // namespace springbok

namespace springbok {
namespace {

/// Holds [0.6, 0.6] (kp 300, kd 10); from t = 0.6 s swings the hip set point back by
/// 0.4 rad, which pushes the foot sideways harder than the cone allows.
class Shove final : public sim::Controller {
 public:
  sim::JointCommands step(const sim::SensorReadings& r) override {
    sim::JointCommands c{};
    for (int j = 0; j < 2; ++j) c[j] = sim::DriveCommand{0.6, 0.0, 300.0, 10.0, 0.0};
    if (r.time_s >= 0.6) c[0].position_rad -= 0.4;
    return c;
  }
};

// Stick, then slip during stance where the force reaches the cone (located by the
// root finder where |f_t| = mu f_n), then stick again when the sliding stops.
TEST(Contact, StanceSlipsWhereTheForceReachesTheConeAndSticksAgain) {
  sim::LegSimulator simulator(simtest::leg(), simtest::sim_config());
  sim::DropSpec spec = simtest::must_show_drop();
  Shove ctrl;
  const sim::RunResult r =
      simulator.run(sim::drop_initial_state(simulator.model(), spec), ctrl, 1.2, {.stop_when_settled = false});
  const double mu = simtest::leg().friction_coefficient;
  const sim::Event* td = r.first(sim::EventKind::kTouchdown);
  ASSERT_TRUE(td);
  EXPECT_FALSE(td->sliding);
  int slip = -1;
  for (std::size_t i = 0; i < r.events.size(); ++i)
    if (r.events[i].kind == sim::EventKind::kSlip) {
      slip = static_cast<int>(i);
      break;
    }
  ASSERT_GE(slip, 0);
  EXPECT_EQ(r.events[slip].phase_before, sim::Phase::kStick);
  EXPECT_GT(r.events[slip].time_s, 0.6);
  bool checked = false;
  for (const sim::LogRow& w : r.log) {
    if (w.event != slip) continue;
    // The stance force at the event sits on the cone: forces of ~1e2 N, the root
    // located to ~1e-14 s, the state to the integrator's 1e-10: 1e-6 N is loose.
    EXPECT_NEAR(std::abs(w.contact_force_n.x()), mu * w.contact_force_n.y(), 1e-6);
    checked = true;
    break;
  }
  EXPECT_TRUE(checked);
  bool stuck_again = false;
  for (std::size_t i = slip; i < r.events.size(); ++i) stuck_again |= r.events[i].kind == sim::EventKind::kStick;
  EXPECT_TRUE(stuck_again);
  EXPECT_LT(r.energy.contact_work_j, 0.0);  // sliding friction dissipated
}

// A command that jumps at a tick makes the contact force jump, which no root sees: the
// simulator then picks the one consistent contact mode (lift off only where the free
// tip accelerates away, else stick inside the cone, else the slide whose acceleration
// agrees with its direction). The leg stands on a joint impedance, and every tick a
// random feed-forward step (seeded, +-60 Nm) hops, slides and sticks it. Whatever
// happens: no contact row pulls or leaves the cone, and a lift-off is never followed by
// a touchdown at the same instant (the Zeno cycle of a stick that pulls while its free
// tip accelerates into the ground, or of a grazing touch taken for an impact).
TEST(Contact, TickCommandJumpsResolveToOneConsistentMode) {
  sim::LegSimulator simulator(simtest::leg(), simtest::sim_config());
  const model::Model& m = simulator.model();
  model::Kinematics k;
  const model::Vec3 q0(0.0, -0.6, -1.2);
  model::forward_kinematics<double>(m, q0, model::Vec3::Zero(), k);
  sim::LegState start;
  start.q = model::Vec3(-k.tip.y(), q0[1], q0[2]);
  struct Shaker final : sim::Controller {
    std::uint64_t state = 20231014;
    double uniform() {  // splitmix64: portable and seeded
      std::uint64_t z = (state += 0x9E3779B97F4A7C15ull);
      z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
      z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
      return static_cast<double>((z ^ (z >> 31)) >> 11) * 0x1.0p-53;
    }
    sim::JointCommands step(const sim::SensorReadings&) override {
      sim::JointCommands c{};
      c[0] = sim::DriveCommand{-0.6, 0.0, 300.0, 8.0, 60.0 * (2.0 * uniform() - 1.0)};
      c[1] = sim::DriveCommand{-1.2, 0.0, 300.0, 8.0, 60.0 * (2.0 * uniform() - 1.0)};
      return c;
    }
  } shaker;
  const sim::RunResult r = simulator.run(start, shaker, 1.0, {.stop_when_settled = false});
  EXPECT_EQ(r.termination, sim::Termination::kDuration) << r.message;
  const double mu = simtest::leg().friction_coefficient;
  int liftoffs = 0, touchdowns = 0, slips = 0;
  for (std::size_t i = 0; i < r.events.size(); ++i) {
    const sim::Event& e = r.events[i];
    liftoffs += e.kind == sim::EventKind::kLiftoff;
    touchdowns += e.kind == sim::EventKind::kTouchdown;
    slips += e.kind == sim::EventKind::kSlip;
    if (e.kind == sim::EventKind::kTouchdown && i > 0 && r.events[i - 1].kind == sim::EventKind::kLiftoff) {
      EXPECT_GT(e.time_s - r.events[i - 1].time_s, 1e-9) << "touchdown at the lift-off's instant, t = " << e.time_s;
    }
  }
  // The test must exercise what it checks: hops, and slips.
  EXPECT_GT(liftoffs, 5);
  EXPECT_GT(touchdowns, 5);
  EXPECT_GT(slips, 5);
  // Forces of ~1e2 N from states at the integrator's 1e-10: 1e-6 N is loose. A flight
  // that starts on the ground must still see the ground: its touchdown root lies 1e-8 m
  // deep (ten times the stance's drift tolerance), so no tip goes deeper than that plus
  // the integrator's 1e-10.
  for (const sim::LogRow& w : r.log) {
    if (w.phase == sim::Phase::kFlight) {
      EXPECT_GE(w.tip_m.y(), simtest::sim_config().ground_height_m - 1.1e-8) << "a tip in flight below the ground at t = " << w.time_s;
    }
    if (w.phase != sim::Phase::kStick && w.phase != sim::Phase::kSlide) continue;
    EXPECT_GE(w.contact_force_n.y(), -1e-6) << "a contact that pulls at t = " << w.time_s;
    EXPECT_LE(std::abs(w.contact_force_n.x()), mu * w.contact_force_n.y() + 1e-6) << "outside the cone at t = " << w.time_s;
  }
  std::printf("1 s of random torque steps: %d lift-offs, %d touchdowns, %d slips, %ld grazing touches\n", liftoffs,
              touchdowns, slips, r.stats.grazing_touches);
}

// The current clamp: a drop stiff enough to saturate the drives is restarted at each
// kink, and the current never exceeds the limit.
TEST(Contact, CurrentClampIsHonouredAndLocated) {
  sim::LegSimulator simulator(simtest::leg(), simtest::sim_config());
  sim::DropSpec spec = simtest::must_show_drop();
  spec.q_landing_rad = {0.6, 1.2};
  spec.kp_nm_per_rad = {2000, 2000};
  spec.kd_nm_s_per_rad = {30, 30};
  const sim::RunResult r = sim::run_drop(simulator, spec);
  EXPECT_NEAR(r.max_abs_iq_a, simtest::leg().actuators[0].peak_current_a, 1e-12);
  EXPECT_GE(r.stats.current_limit_switches, 2);
  for (const sim::LogRow& w : r.log)
    for (double i : w.iq_a) EXPECT_LE(std::abs(i), simtest::leg().actuators[0].peak_current_a);
}

}  // namespace
}  // namespace springbok
