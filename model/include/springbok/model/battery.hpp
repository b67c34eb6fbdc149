#pragma once
// Energy flow between the drives and the battery (paper eqs. 33-34).
#include <cmath>

#include "springbok/model/leg_model.hpp"

namespace springbok::model {

/// Electrical power into the battery from one actuator [W] (positive: regenerating):
///   p = -1.5 R i_q^2 - 1.5 L_q i_q di_q/dt - Kt i_q w_m,  w_m = qdot / eta.
/// The inductive term is conservative and small; pass di_q/dt = 0 to drop it.
template <class S>
S battery_power_w(const ActuatorConfig& a, const S& iq, const S& diq_dt, const S& qdot) {
  return -1.5 * a.phase_resistance_ohm * iq * iq - 1.5 * a.q_axis_inductance_h * iq * diq_dt -
         a.kt_nm_per_a * iq * (qdot / a.eta());
}

/// Copper loss of one actuator [W], the part of the drive power that heats the phases.
template <class S>
S copper_loss_w(const ActuatorConfig& a, const S& iq) {
  return 1.5 * a.phase_resistance_ohm * iq * iq;
}

/// The battery as an open-circuit voltage behind an internal resistance.
struct BusState {
  double voltage_v = 0;  ///< at the drives' terminals
  double current_a = 0;  ///< into the battery (negative: discharging)
  bool feasible = true;  ///< false if the pack cannot deliver the demanded power
};

/// Bus voltage and current when `power_into_battery_w` flows into the pack:
/// (V_oc + R I) I = P. Regeneration raises the bus voltage above V_oc.
BusState bus_state(const BatteryConfig& b, double power_into_battery_w);

}  // namespace springbok::model
