#pragma once
// Shared set-up of the simulator tests: the shipped leg and sim configs and
// variations of them.
#include "springbok/model/leg_config.hpp"
#include "springbok/sim/drop.hpp"
#include "springbok/sim/sim_config.hpp"

namespace springbok::simtest {

const model::LegConfig& leg();
const sim::SimConfig& sim_config();  ///< config/sim.yaml as shipped

/// The shipped leg without any dissipation: no joint friction, no phase resistance.
model::LegConfig lossless_leg();

/// The must-show drop: 0.5 m, q_landing [0.6, 0.6], kp 300, kd 10.
sim::DropSpec must_show_drop();

}  // namespace springbok::simtest
