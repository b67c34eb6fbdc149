#pragma once
// The phase machine's transition table: every (phase, event) pair has one answer,
// written out in transitions.cpp; no transition happens anywhere else.
#include <cstdint>

#include "springbok/fsm/executive_io.hpp"

namespace springbok::fsm {

/// What a tick's checks found, in the priority the executive asks them: the safety
/// check first, then the phase's own check_transition (which reads the request).
enum class Event : std::uint8_t {
  kNone,
  kFaultDetected,     ///< a safety check failed (the reason is the FaultCode)
  kStart,             ///< Request::kStart
  kJump,              ///< Request::kJump
  kStop,              ///< Request::kStop (pending until a phase can honour it)
  kReset,             ///< Request::kReset
  kSettled,           ///< Settle: move done and held, the foot placed (or its placement timed out)
  kDwellElapsed,      ///< Stance, cyclic mode
  kLiftoff,           ///< the contact detector released (gated)
  kLiftoffMissed,     ///< the thrust table ended without lift-off
  kTouchdown,         ///< the contact detector attached (gated)
  kTouchdownMissed,   ///< no touchdown long after the predicted one
  kTouchdownDone,     ///< Touchdown lasts one tick
  kAtRest,            ///< Braking: joints still long enough
  kBrakingTimeout,    ///< Braking: max duration reached
  kRecovered,         ///< Recover: move done and held, the foot placed (or its placement timed out)
  /// Thrust: the observer's ground force, averaged over thrust.stance_check_window_s,
  /// fell below thrust.stance_min_force_n before the lift-off window (the plan assumes
  /// the foot loaded); Braking after such an abort: the force is still not back;
  /// Settle / Recover: the foot's placement timed out with no ground force.
  kStanceLost,
  kParked,            ///< Park: moved, held, released, and the joints still (or the rest timed out)
};
inline constexpr int kNumEvents = static_cast<int>(Event::kParked) + 1;
inline constexpr int kNumPhases = static_cast<int>(Phase::kPark) + 1;

/// The table's answer; the phase itself means "stay".
Phase next_phase(Phase from, Event event);

const char* to_string(Phase p);
const char* to_string(Event e);
const char* to_string(FaultCode f);

}  // namespace springbok::fsm
