#include "springbok/sim/sensors.hpp"

#include <cmath>

namespace springbok::sim {

double NormalRng::normal() {
  if (has_spare_) {
    has_spare_ = false;
    return spare_;
  }
  // Marsaglia's polar method: only +, *, sqrt (correctly rounded) and log.
  double u, v, s;
  do {
    u = 2.0 * uniform() - 1.0;
    v = 2.0 * uniform() - 1.0;
    s = u * u + v * v;
  } while (s >= 1.0 || s == 0.0);
  const double f = std::sqrt(-2.0 * std::log(s) / s);
  spare_ = v * f;
  has_spare_ = true;
  return u * f;
}

namespace {
// The missed-reply stream's seed: a fixed odd constant (the 64-bit golden ratio) mixed
// into the sensor seed, so the two streams differ for every seed.
std::uint64_t reply_seed(std::uint64_t seed) { return seed ^ 0x9E3779B97F4A7C15ULL; }
}  // namespace

SensorModel::SensorModel(const SensorConfig& config, double tick_s)
    : c_(config), tick_s_(tick_s), rng_(config.seed), reply_rng_(reply_seed(config.seed)) {
  const double wc = 2.0 * M_PI * c_.velocity_filter_cutoff_hz;
  alpha_ = tick_s_ * wc / (1.0 + tick_s_ * wc);
}

double SensorModel::quantise(double x, double res) { return res > 0 ? std::nearbyint(x / res) * res : x; }

void SensorModel::reset(const std::array<double, 2>& q0) {
  rng_ = NormalRng(c_.seed);
  reply_rng_ = NormalRng(reply_seed(c_.seed));
  last_ = SensorReadings{};
  for (int j = 0; j < 2; ++j) {
    prev_pos_[j] = quantise(q0[j], c_.encoder_resolution_rad);
    vel_[j] = 0;
  }
  first_ = true;
}

SensorReadings SensorModel::read(double t, const std::array<double, 2>& q, const std::array<double, 2>& iq,
                                 double bus_v) {
  SensorReadings r;
  r.time_s = t;
  r.bus_voltage_v = bus_v;
  for (int j = 0; j < 2; ++j) {
    // Draw every deviate every tick, whatever its std: the stream never depends on
    // which noises are switched on.
    const double n_pos = rng_.normal(), n_vel = rng_.normal(), n_cur = rng_.normal();
    const double enc = quantise(q[j], c_.encoder_resolution_rad);
    if (!first_) {
      const double fd = (enc - prev_pos_[j]) / tick_s_;
      vel_[j] += alpha_ * (fd - vel_[j]);
    }
    prev_pos_[j] = enc;
    r.position_rad[j] = enc + c_.position_noise_std_rad * n_pos;
    r.velocity_rad_per_s[j] = vel_[j] + c_.velocity_noise_std_rad_per_s * n_vel;
    r.current_a[j] = quantise(iq[j] + c_.current_noise_std_a * n_cur, c_.current_resolution_a);
    // A missed reply: the bus delivered nothing new for this joint (the drive's own
    // filter runs on). Never on the first reading, which has nothing to hold.
    const bool missed = reply_rng_.uniform() < c_.missed_reply_probability;
    if (missed && !first_) {
      r.position_rad[j] = last_.position_rad[j];
      r.velocity_rad_per_s[j] = last_.velocity_rad_per_s[j];
      r.current_a[j] = last_.current_a[j];
      r.fresh[j] = false;
    }
  }
  first_ = false;
  last_ = r;
  return r;
}

}  // namespace springbok::sim
