#pragma once
// The time stepper under the tick/event loop (docs/sim.md, "State and integrator"): it
// owns y, advances it with LegDynamics' right-hand side, and stops at the next root
// of LegDynamics' root functions or at the stop time (the next tick).
#include <memory>
#include <string>

#include "leg_dynamics.hpp"

namespace springbok::sim::detail {

enum class StepOutcome {
  kStep,      ///< an internal step, short of the stop time
  kRoot,      ///< a root found at the returned t (root_info says which)
  kStopTime,  ///< reached the stop time
  kFailure,   ///< the step failed (last_error says why)
};

class OdeIntegrator {
 public:
  virtual ~OdeIntegrator() = default;
  /// The state y (kNy values), read and written between steps; a write takes effect
  /// with the next restart().
  virtual double* y() = 0;
  /// Starts afresh at t from y(), in the present phase (its method and root
  /// directions), stopping at t_stop: after a state, phase or right-hand-side jump.
  /// `event`: the state or the phase jumped (not only the command), so the step size
  /// of before says nothing about the motion to come.
  virtual void restart(double t, double t_stop, bool event) = 0;
  /// Goes on without a restart (nothing jumped) to a new stop time.
  virtual void set_stop_time(double t_stop) = 0;
  /// One internal step towards t_stop; t is set to where it ended.
  virtual StepOutcome step(double t_stop, double& t) = 0;
  /// found[i] != 0 for each root function that has a root at the last kRoot.
  virtual void root_info(int* found) = 0;
  virtual const std::string& last_error() const = 0;
};

/// SUNDIALS CVODE: Adams-Moulton in the rigid phases, BDF in compliant contact.
std::unique_ptr<OdeIntegrator> make_cvode_integrator(LegDynamics& dynamics);
/// SUNDIALS ARKODE ERKStep with the configured explicit table.
std::unique_ptr<OdeIntegrator> make_arkode_erk_integrator(LegDynamics& dynamics);
/// The one the config names (integrator.method).
std::unique_ptr<OdeIntegrator> make_integrator(LegDynamics& dynamics);

}  // namespace springbok::sim::detail
