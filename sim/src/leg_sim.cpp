#include "springbok/sim/leg_sim.hpp"

#include "leg_dynamics.hpp"
#include "ode_integrator.hpp"
#include "run_loop.hpp"

namespace springbok::sim {

const char* to_string(Phase p) {
  switch (p) {
    case Phase::kFlight: return "flight";
    case Phase::kStick: return "stick";
    case Phase::kSlide: return "slide";
    case Phase::kCompliant: return "compliant_contact";
    case Phase::kClamped: return "base_clamped";
  }
  return "?";
}

const char* to_string(EventKind k) {
  switch (k) {
    case EventKind::kTouchdown: return "touchdown";
    case EventKind::kLiftoff: return "liftoff";
    case EventKind::kSlip: return "slip";
    case EventKind::kStick: return "stick";
    case EventKind::kSlideReversal: return "slide_reversal";
    case EventKind::kEndStop: return "end_stop";
    case EventKind::kKneeGround: return "knee_ground";
    case EventKind::kHipGround: return "hip_ground";
    case EventKind::kGuideEnd: return "guide_lower_end";
    case EventKind::kContactStart: return "contact_start";
    case EventKind::kContactEnd: return "contact_end";
    case EventKind::kJam: return "painleve_jam";
  }
  return "?";
}

const char* to_string(Termination t) {
  switch (t) {
    case Termination::kDuration: return "duration";
    case Termination::kSettled: return "settled";
    case Termination::kKneeGround: return "knee_ground";
    case Termination::kHipGround: return "hip_ground";
    case Termination::kGuideEnd: return "guide_lower_end";
    case Termination::kTooManyEvents: return "too_many_events";
    case Termination::kIntegratorFailure: return "integrator_failure";
    case Termination::kControllerFinished: return "controller_finished";
  }
  return "?";
}

const Event* RunResult::first(EventKind k) const {
  for (const Event& e : events)
    if (e.kind == k) return &e;
  return nullptr;
}

double mechanical_energy(const model::Model& m, const LegState& s) {
  return model::kinetic_energy(m, s.q, s.v) + model::potential_energy(m, s.q);
}

struct LegSimulator::Impl {
  detail::LegDynamics dynamics;
  std::unique_ptr<detail::OdeIntegrator> integrator;
  Impl(const model::LegConfig& leg, const SimConfig& c) : dynamics(leg, c), integrator(detail::make_integrator(dynamics)) {}
};

LegSimulator::LegSimulator(const model::LegConfig& leg, const SimConfig& config)
    : impl_(std::make_unique<Impl>(leg, config)) {}
LegSimulator::~LegSimulator() = default;
const model::Model& LegSimulator::model() const { return impl_->dynamics.m; }
const SimConfig& LegSimulator::config() const { return impl_->dynamics.cfg; }

RunResult LegSimulator::run(const LegState& initial, Controller& controller, double duration_s,
                            const RunOptions& options) {
  detail::RunLoop loop(impl_->dynamics, *impl_->integrator, controller, options);
  return loop.run(initial, duration_s);
}

}  // namespace springbok::sim
