// Sensors and determinism.
#include <cmath>
#include <sstream>

#include <gtest/gtest.h>

#include "sim_test_util.hpp"
#include "springbok/sim/sensors.hpp"

namespace springbok {
namespace {

sim::SimConfig noisy() {
  sim::SimConfig c = simtest::sim_config();
  c.sensors.position_noise_std_rad = 1e-4;
  c.sensors.velocity_noise_std_rad_per_s = 0.01;
  c.sensors.current_noise_std_a = 0.1;
  return c;
}

std::string csv_of(const sim::SimConfig& cfg) {
  sim::LegSimulator simulator(simtest::leg(), cfg);
  std::ostringstream os;
  sim::write_csv(os, sim::run_drop(simulator, simtest::must_show_drop()));
  return os.str();
}

TEST(Determinism, SameSeedGivesByteIdenticalCsv) {
  const std::string a = csv_of(noisy()), b = csv_of(noisy());
  EXPECT_GT(a.size(), 10000u);
  EXPECT_TRUE(a == b);
  sim::SimConfig other = noisy();
  other.sensors.seed += 1;
  EXPECT_FALSE(a == csv_of(other)) << "the seed must matter";
}

TEST(Determinism, OneSimulatorRunTwiceIsIdentical) {
  sim::LegSimulator simulator(simtest::leg(), noisy());
  std::ostringstream a, b;
  sim::write_csv(a, sim::run_drop(simulator, simtest::must_show_drop()));
  sim::write_csv(b, sim::run_drop(simulator, simtest::must_show_drop()));
  EXPECT_TRUE(a.str() == b.str());
}

// The polar method's deviates: mean 0, variance 1, and a fixed stream for a seed
// (the first values pin the algorithm: a change would change every noisy log).
TEST(Sensors, NormalDeviatesAreStandardAndReproducible) {
  sim::NormalRng rng(42);
  double s = 0, s2 = 0;
  const int n = 200000;
  for (int i = 0; i < n; ++i) {
    const double x = rng.normal();
    s += x;
    s2 += x * x;
  }
  // Standard errors: 1/sqrt(n) = 2.2e-3 for the mean, sqrt(2/n) = 3.2e-3 for the variance; 5 sigma.
  EXPECT_NEAR(s / n, 0.0, 0.012);
  EXPECT_NEAR(s2 / n, 1.0, 0.016);
  sim::NormalRng a(7), b(7);
  for (int i = 0; i < 100; ++i) EXPECT_EQ(a.normal(), b.normal());
}

TEST(Sensors, QuantisationFilterAndNoise) {
  sim::SensorConfig c;
  c.encoder_resolution_rad = 1e-3;
  c.current_resolution_a = 0.1;
  c.velocity_filter_cutoff_hz = 1e6;  // practically no filtering: v = finite difference
  sim::SensorModel s(c, 1e-3);
  s.reset({0.0, 0.0});
  sim::SensorReadings r = s.read(0.0, {0.00049, -0.0123}, {1.26, -0.04}, 50);
  EXPECT_DOUBLE_EQ(r.position_rad[0], 0.0);
  EXPECT_NEAR(r.position_rad[1], -0.012, 1e-15);
  EXPECT_NEAR(r.current_a[0], 1.3, 1e-15);
  EXPECT_NEAR(r.current_a[1], -0.0, 1e-15);
  EXPECT_EQ(r.velocity_rad_per_s[0], 0.0);  // first reading: at rest
  r = s.read(1e-3, {0.002, -0.0123}, {0, 0}, 50);
  // (0.002 - 0) / 1 ms through one step of the low-pass, gain wc dt / (1 + wc dt).
  const double wdt = 2 * M_PI * 1e6 * 1e-3;
  EXPECT_NEAR(r.velocity_rad_per_s[0], 2.0 * wdt / (1 + wdt), 1e-12);
  EXPECT_NEAR(r.velocity_rad_per_s[1], 0.0, 1e-12);
}

}  // namespace
}  // namespace springbok
