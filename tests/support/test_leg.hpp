#pragma once
// The shipped leg and random states over its joint ranges, shared by the tests.
#include <random>

#include "springbok/model/leg_model.hpp"

namespace springbok::testing {

inline const model::LegConfig& shipped_leg_config() {
  static const model::LegConfig c = model::load_leg_config(SPRINGBOK_CONFIG_DIR "/awesome_leg.yaml");
  return c;
}

inline model::Model shipped_leg(bool rotor_inertia_in_mass_matrix = false) {
  return model::Model::from_config(shipped_leg_config(),
                                   model::ModelOptions{.rotor_inertia_in_mass_matrix = rotor_inertia_in_mass_matrix});
}

/// Seeded random states: joints within +-2.3 rad (inside the 2.4 rad limits), joint
/// speeds up to the 20 rad/s limit scaled by `speed`, guide speed a fifth of that,
/// joint torques up to the 112 Nm limit.
struct RandomLegStates {
  explicit RandomLegStates(std::uint64_t seed, double speed = 0.75) : rng(seed), vel(-20.0 * speed, 20.0 * speed) {}
  model::Vec3 q(double z_base = 0.5) { return {z_base, ang(rng), ang(rng)}; }
  model::Vec3 v() { return {0.2 * vel(rng), vel(rng), vel(rng)}; }
  model::Vec3 tau() { return {0.0, trq(rng), trq(rng)}; }
  std::mt19937_64 rng;
  std::uniform_real_distribution<double> ang{-2.3, 2.3}, vel, trq{-112.0, 112.0};
};

}  // namespace springbok::testing
