#include "springbok/model/battery.hpp"

namespace springbok::model {

BusState bus_state(const BatteryConfig& b, double p) {
  const double v_oc = b.nominal_voltage_v;
  const double r = b.internal_resistance_ohm;
  BusState s;
  if (r == 0.0) {
    s.voltage_v = v_oc;
    s.current_a = p / v_oc;
    return s;
  }
  const double disc = v_oc * v_oc + 4.0 * r * p;
  if (disc < 0.0) {  // beyond the pack's maximum power transfer
    s.feasible = false;
    s.current_a = -v_oc / (2.0 * r);
    s.voltage_v = v_oc / 2.0;
    return s;
  }
  // The root that tends to P / V_oc as R -> 0, written to avoid cancellation.
  s.current_a = 2.0 * p / (v_oc + std::sqrt(disc));
  s.voltage_v = v_oc + r * s.current_a;
  if (-s.current_a > b.peak_discharge_current_a) s.feasible = false;
  return s;
}

}  // namespace springbok::model
