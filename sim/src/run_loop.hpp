#pragma once
// One run of LegSimulator (docs/sim.md): the tick loop (run_loop.cpp: sensors, the
// controller's command held for a tick, drift projection, the log) and the events at
// the integrator's roots with the contact-mode resolution (contact_events.cpp).
#include "leg_dynamics.hpp"
#include "ode_integrator.hpp"
#include "springbok/sim/sensors.hpp"

namespace springbok::sim::detail {

class RunLoop {
 public:
  RunLoop(LegDynamics& dynamics, OdeIntegrator& integrator, Controller& controller, const RunOptions& options);
  RunResult run(const LegState& initial, double duration_s);

 private:
  // run_loop.cpp
  LegState state() { return LegDynamics::state(integ_.y()); }
  void set_state(const LegState& s) { LegDynamics::set_state(integ_.y(), s); }
  void make_row(double t, int event_index);
  void read_sensors(double t);
  void track();
  Event& add_event(double t, EventKind kind, Phase before, const LegState& st);

  // contact_events.cpp
  void jam(double t, Phase before);
  bool slide_or_jam(double t, double sigma, Phase before, EventKind kind);
  void resolve_contact(double t, Phase before, EventKind slide_kind);
  bool handle_roots(double t);
  /// The flight's touchdown root: the impact map (or a grazing touch); false when grazing.
  bool touch_down(double t, const LegState& st);

  LegDynamics& s_;
  OdeIntegrator& integ_;
  Controller& controller_;
  const RunOptions& options_;
  RunResult r_;
  EnergyLedger discrete_;  // impact and projection losses (not ODE states)
  SensorModel sensors_;
  SensorReadings readings_;
  Eval e_;
};

}  // namespace springbok::sim::detail
