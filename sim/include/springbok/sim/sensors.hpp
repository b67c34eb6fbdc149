#pragma once
// Sensor emulation: encoder quantisation, velocity estimate, current measurement,
// each with noise from a seeded generator. The normal deviates come from
// std::mt19937_64 (fully specified by the standard) through Marsaglia's polar
// method written here, because std::normal_distribution is implementation-defined:
// the same seed and config give bit-identical readings with any standard library.
#include <array>
#include <cstdint>
#include <random>

#include "springbok/sim/sim_config.hpp"

namespace springbok::sim {

/// Standard normal deviates, reproducible across standard libraries.
class NormalRng {
 public:
  explicit NormalRng(std::uint64_t seed) : gen_(seed) {}
  /// Uniform in the open interval (0, 1) from the top 53 bits.
  double uniform() { return (static_cast<double>(gen_() >> 11) + 0.5) * 0x1.0p-53; }
  double normal();

 private:
  std::mt19937_64 gen_;
  bool has_spare_ = false;
  double spare_ = 0;
};

/// What the controller sees at a tick (timestamped by the simulator's clock).
struct SensorReadings {
  double time_s = 0;
  std::array<double, 2> position_rad{};        ///< hip, knee: quantised encoder + noise
  std::array<double, 2> velocity_rad_per_s{};  ///< filtered finite difference of the encoder
  std::array<double, 2> current_a{};           ///< measured i_q
  double bus_voltage_v = 0;
  /// false: this joint's reply was missed (SensorConfig::missed_reply_probability),
  /// and its three values are the previous reading's.
  std::array<bool, 2> fresh{true, true};
};

class SensorModel {
 public:
  SensorModel(const SensorConfig& config, double tick_s);
  /// Restarts the noise stream and the velocity filter (first reading at rest).
  void reset(const std::array<double, 2>& q0);
  SensorReadings read(double t, const std::array<double, 2>& q, const std::array<double, 2>& iq, double bus_v);

 private:
  static double quantise(double x, double res);
  SensorConfig c_;
  double tick_s_;
  double alpha_;  ///< low-pass gain per tick
  NormalRng rng_;
  NormalRng reply_rng_;  ///< missed replies: a stream of its own (the noise stream never changes)
  std::array<double, 2> prev_pos_{}, vel_{};
  SensorReadings last_{};
  bool first_ = true;
};

}  // namespace springbok::sim
