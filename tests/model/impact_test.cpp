// The three impact maps, each against its own closed form and promises.
#include <random>

#include <gtest/gtest.h>

#include "test_leg.hpp"

#include "springbok/model/impact.hpp"

namespace springbok::model {
namespace {

Model leg(bool rotor = false) { return testing::shipped_leg(rotor); }

Mat23 tip_jacobian(const Model& m, const Vec3& q) {
  Kinematics k;
  forward_kinematics<double>(m, q, Vec3::Zero(), k);
  return k.J_tip;
}

// Random configurations with the tip approaching the ground (an impact happens).
struct RandomImpacts {
  const Model& m;
  std::mt19937_64 rng{17};
  std::uniform_real_distribution<double> ang{-2.3, 2.3}, jv{-3.0, 3.0}, fall{-4.0, -0.5};
  std::pair<Vec3, Vec3> next() {
    for (;;) {
      const Vec3 q(0.7, ang(rng), ang(rng)), v(fall(rng), jv(rng), jv(rng));
      if (tip_jacobian(m, q).row(1).dot(v) < -1e-3) return {q, v};
    }
  }
};

// All three maps are linear algebra on 3x3 / 2x2 systems of well-conditioned
// matrices: residuals are rounding-level, 1e-10 m/s is far above that.
constexpr double kVelTol = 1e-10;

TEST(Impact, VerticalImpulseStopsTheNormalVelocityOnlyAndMatchesEq28) {
  const Model m = leg();
  RandomImpacts gen{m};
  for (int trial = 0; trial < 200; ++trial) {
    const auto [q, v] = gen.next();
    const ImpactResult r = impact_vertical_impulse(m, q, v);
    const Mat23 J = tip_jacobian(m, q);
    EXPECT_NEAR(J.row(1).dot(r.v_plus), 0.0, kVelTol);
    EXPECT_EQ(r.impulse_ns.x(), 0.0);
    // Eq. 26 with a purely normal impulse: dE = 0.5 f_n (vz+ + vz-), vz+ = 0.
    const double vz_minus = J.row(1).dot(v);
    EXPECT_NEAR(r.energy_lost_j, -0.5 * r.impulse_ns.y() * vz_minus, 1e-9 * std::max(1.0, r.energy_lost_j));
    EXPECT_GE(r.energy_lost_j, -1e-12);
  }
}

TEST(Impact, StickingStopsTheTipAndNeverGainsEnergy) {
  for (bool rotor : {false, true}) {
    const Model m = leg(rotor);
    RandomImpacts gen{m};
    for (int trial = 0; trial < 200; ++trial) {
      const auto [q, v] = gen.next();
      const ImpactResult r = impact_sticking(m, q, v);
      EXPECT_LE((tip_jacobian(m, q) * r.v_plus).norm(), kVelTol);
      EXPECT_GE(r.energy_lost_j, -1e-12);
      EXPECT_FALSE(r.sliding);
    }
  }
}

// When the sticking impulse pushes (f_z >= 0), a wide enough cone always contains
// it and the Coulomb map must stick. When stopping the tip would need the ground to
// pull (possible for fast joint motion), no cone holds it and the tip slides.
TEST(Impact, CoulombEqualsStickingWhenTheConeIsWide) {
  const Model m = leg();
  RandomImpacts gen{m};
  int pushing = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const auto [q, v] = gen.next();
    const ImpactResult wide = impact_coulomb(m, q, v, 1e9);
    const ImpactResult stick = impact_sticking(m, q, v);
    if (stick.impulse_ns.y() >= 0.0) {
      ++pushing;
      EXPECT_LE((wide.v_plus - stick.v_plus).norm(), 1e-12 * std::max(1.0, stick.v_plus.norm()));
      EXPECT_FALSE(wide.sliding);
    } else {
      EXPECT_TRUE(wide.sliding);
    }
  }
  EXPECT_GT(pushing, 150);
}

TEST(Impact, CoulombSlidesOnTheConeEdgeAgainstTheSlipAndDissipates) {
  const Model m = leg();
  const double mu = 0.6;
  RandomImpacts gen{m};
  int slid = 0, stuck = 0;
  for (int trial = 0; trial < 400; ++trial) {
    const auto [q, v] = gen.next();
    const ImpactResult r = impact_coulomb(m, q, v, mu);
    const Mat23 J = tip_jacobian(m, q);
    EXPECT_GE(r.energy_lost_j, -1e-12) << "trial " << trial;
    EXPECT_GE(r.impulse_ns.y(), 0.0);
    EXPECT_LE(std::abs(r.impulse_ns.x()), mu * r.impulse_ns.y() * (1 + 1e-12));
    if (r.sliding) {
      ++slid;
      EXPECT_NEAR(std::abs(r.impulse_ns.x()), mu * r.impulse_ns.y(), 1e-9 * r.impulse_ns.y());
      EXPECT_NEAR(J.row(1).dot(r.v_plus), 0.0, kVelTol);
      // Friction opposes the remaining slip: impulse and tangential velocity differ in sign.
      EXPECT_LE(r.impulse_ns.x() * J.row(0).dot(r.v_plus), 1e-12);
    } else {
      ++stuck;
      EXPECT_LE((J * r.v_plus).norm(), kVelTol);
    }
  }
  EXPECT_GT(slid, 10);  // the random set exercises both branches
  EXPECT_GT(stuck, 10);
}

// Straight leg, vertical fall: the tip Jacobian's z row is [1, 0, 0] up to the
// CoM's micrometre x offsets, so the whole mass is stopped: rho = -M (closed form).
TEST(Impact, StraightLegRatioIsTheWholeMass) {
  const Model m = leg();
  EXPECT_NEAR(impact_ratio_vertical_impulse(m, 0.0, 0.0), -m.total_mass_kg, 1e-6 * m.total_mass_kg);
  EXPECT_NEAR(impact_ratio_sticking(m, 0.0, 0.0), -m.total_mass_kg, 1e-6 * m.total_mass_kg);
}

TEST(Impact, RatioMatchesTheMapAppliedToAVerticalFall) {
  const Model m = leg();
  for (const auto& [qh, qk] : {std::pair{0.6, 0.6}, {1.2, 1.2}, {0.8, 0.4}, {0.6, 1.2}, {0.4, -0.4}}) {
    const double v_fall = -2.7;
    const ImpactResult r = impact_vertical_impulse(m, Vec3(0.5, qh, qk), Vec3(v_fall, 0, 0));
    EXPECT_NEAR(r.impulse_ns.y() / v_fall, impact_ratio_vertical_impulse(m, qh, qk), 1e-12);
    const ImpactResult s = impact_sticking(m, Vec3(0.5, qh, qk), Vec3(v_fall, 0, 0));
    EXPECT_NEAR(s.impulse_ns.y() / v_fall, impact_ratio_sticking(m, qh, qk), 1e-12);
  }
}

}  // namespace
}  // namespace springbok::model
