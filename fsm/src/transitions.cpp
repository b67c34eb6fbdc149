#include "springbok/fsm/transitions.hpp"

#include <array>

namespace springbok::fsm {

namespace {
// Row per phase: the events that leave it and where to. Every pair not listed stays.
// Fault is reachable from every phase but itself; Fault leaves only by kReset.
struct Edge {
  Phase from;
  Event event;
  Phase to;
};
constexpr Edge kEdges[] = {
    {Phase::kPassive, Event::kStart, Phase::kSettle},
    {Phase::kPassive, Event::kFaultDetected, Phase::kFault},

    {Phase::kSettle, Event::kSettled, Phase::kStance},
    {Phase::kSettle, Event::kStop, Phase::kPark},
    {Phase::kSettle, Event::kStanceLost, Phase::kFault},  // the foot's placement timed out, unloaded
    {Phase::kSettle, Event::kFaultDetected, Phase::kFault},

    {Phase::kStance, Event::kJump, Phase::kThrust},
    {Phase::kStance, Event::kDwellElapsed, Phase::kThrust},
    {Phase::kStance, Event::kStop, Phase::kPark},
    {Phase::kStance, Event::kFaultDetected, Phase::kFault},

    {Phase::kThrust, Event::kLiftoff, Phase::kFlight},
    {Phase::kThrust, Event::kLiftoffMissed, Phase::kFault},
    {Phase::kThrust, Event::kStanceLost, Phase::kBraking},  // abort: landing impedance where the leg is
    {Phase::kThrust, Event::kFaultDetected, Phase::kFault},

    {Phase::kFlight, Event::kTouchdown, Phase::kTouchdown},
    {Phase::kFlight, Event::kTouchdownMissed, Phase::kFault},
    {Phase::kFlight, Event::kFaultDetected, Phase::kFault},

    {Phase::kTouchdown, Event::kTouchdownDone, Phase::kBraking},
    {Phase::kTouchdown, Event::kFaultDetected, Phase::kFault},

    {Phase::kBraking, Event::kAtRest, Phase::kRecover},
    {Phase::kBraking, Event::kBrakingTimeout, Phase::kRecover},
    {Phase::kBraking, Event::kStanceLost, Phase::kFault},  // after an abort, the foot not back down
    {Phase::kBraking, Event::kFaultDetected, Phase::kFault},

    {Phase::kRecover, Event::kRecovered, Phase::kStance},
    {Phase::kRecover, Event::kStanceLost, Phase::kFault},  // the foot's placement timed out, unloaded
    {Phase::kRecover, Event::kFaultDetected, Phase::kFault},

    {Phase::kFault, Event::kReset, Phase::kPassive},

    {Phase::kPark, Event::kParked, Phase::kPassive},
    {Phase::kPark, Event::kFaultDetected, Phase::kFault},
};

using Table = std::array<std::array<Phase, kNumEvents>, kNumPhases>;
constexpr Table build() {
  Table t{};
  for (int p = 0; p < kNumPhases; ++p)
    for (int e = 0; e < kNumEvents; ++e) t[p][e] = static_cast<Phase>(p);
  for (const Edge& edge : kEdges) t[static_cast<int>(edge.from)][static_cast<int>(edge.event)] = edge.to;
  return t;
}
constexpr Table kTable = build();
}  // namespace

Phase next_phase(Phase from, Event event) {
  const int p = static_cast<int>(from), e = static_cast<int>(event);
  if (p < 0 || p >= kNumPhases || e < 0 || e >= kNumEvents) return Phase::kFault;
  return kTable[p][e];
}

const char* to_string(Phase p) {
  switch (p) {
    case Phase::kPassive: return "passive";
    case Phase::kSettle: return "settle";
    case Phase::kStance: return "stance";
    case Phase::kThrust: return "thrust";
    case Phase::kFlight: return "flight";
    case Phase::kTouchdown: return "touchdown";
    case Phase::kBraking: return "braking";
    case Phase::kRecover: return "recover";
    case Phase::kFault: return "fault";
    case Phase::kPark: return "park";
  }
  return "?";
}

const char* to_string(Event e) {
  switch (e) {
    case Event::kNone: return "none";
    case Event::kFaultDetected: return "fault_detected";
    case Event::kStart: return "start";
    case Event::kJump: return "jump";
    case Event::kStop: return "stop";
    case Event::kReset: return "reset";
    case Event::kSettled: return "settled";
    case Event::kDwellElapsed: return "dwell_elapsed";
    case Event::kLiftoff: return "liftoff";
    case Event::kLiftoffMissed: return "liftoff_missed";
    case Event::kTouchdown: return "touchdown";
    case Event::kTouchdownMissed: return "touchdown_missed";
    case Event::kTouchdownDone: return "touchdown_done";
    case Event::kAtRest: return "at_rest";
    case Event::kBrakingTimeout: return "braking_timeout";
    case Event::kRecovered: return "recovered";
    case Event::kStanceLost: return "stance_lost";
    case Event::kParked: return "parked";
  }
  return "?";
}

const char* to_string(FaultCode f) {
  switch (f) {
    case FaultCode::kNone: return "none";
    case FaultCode::kNonFiniteInput: return "non_finite_input";
    case FaultCode::kPositionLimit: return "position_limit";
    case FaultCode::kSpeedLimit: return "speed_limit";
    case FaultCode::kCurrentLimit: return "current_limit";
    case FaultCode::kBusUnderVoltage: return "bus_under_voltage";
    case FaultCode::kBusOverVoltage: return "bus_over_voltage";
    case FaultCode::kDriveStale: return "drive_stale";
    case FaultCode::kEstimatorUnhealthy: return "estimator_unhealthy";
    case FaultCode::kTimeNotMonotonic: return "time_not_monotonic";
    case FaultCode::kTableRefused: return "table_refused";
    case FaultCode::kNonFiniteCommand: return "non_finite_command";
    case FaultCode::kLiftoffNotDetected: return "liftoff_not_detected";
    case FaultCode::kTouchdownNotDetected: return "touchdown_not_detected";
    case FaultCode::kCommandOutOfRange: return "command_out_of_range";
    case FaultCode::kStanceLost: return "stance_lost";
    case FaultCode::kStancePlacementRefused: return "stance_placement_refused";
  }
  return "?";
}

}  // namespace springbok::fsm
