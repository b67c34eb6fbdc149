// The transition table, pair by pair: every (phase, event) against the specification
// written here a second time, as a switch (docs/executive.md).
#include <set>
#include <string>

#include <gtest/gtest.h>

#include "springbok/fsm/transitions.hpp"

namespace springbok::fsm {
namespace {

// The specification: where each phase goes on each event; anything else stays.
Phase specified(Phase p, Event e) {
  if (p != Phase::kFault && e == Event::kFaultDetected) return Phase::kFault;
  switch (p) {
    case Phase::kPassive: return e == Event::kStart ? Phase::kSettle : p;
    case Phase::kSettle:
      if (e == Event::kSettled) return Phase::kStance;
      if (e == Event::kStop) return Phase::kPark;  // the controlled stop
      if (e == Event::kStanceLost) return Phase::kFault;  // the foot's placement timed out, unloaded
      return p;
    case Phase::kStance:
      if (e == Event::kJump || e == Event::kDwellElapsed) return Phase::kThrust;
      if (e == Event::kStop) return Phase::kPark;
      return p;
    case Phase::kThrust:
      if (e == Event::kLiftoff) return Phase::kFlight;
      if (e == Event::kLiftoffMissed) return Phase::kFault;
      if (e == Event::kStanceLost) return Phase::kBraking;  // the stance check's abort
      return p;
    case Phase::kFlight:
      if (e == Event::kTouchdown) return Phase::kTouchdown;
      if (e == Event::kTouchdownMissed) return Phase::kFault;
      return p;
    case Phase::kTouchdown: return e == Event::kTouchdownDone ? Phase::kBraking : p;
    case Phase::kBraking:
      if (e == Event::kAtRest || e == Event::kBrakingTimeout) return Phase::kRecover;
      if (e == Event::kStanceLost) return Phase::kFault;  // after an abort, the foot not back
      return p;
    case Phase::kRecover:
      if (e == Event::kRecovered) return Phase::kStance;
      if (e == Event::kStanceLost) return Phase::kFault;  // the foot's placement timed out, unloaded
      return p;
    case Phase::kFault: return e == Event::kReset ? Phase::kPassive : p;
    case Phase::kPark: return e == Event::kParked ? Phase::kPassive : p;
  }
  return Phase::kFault;
}

TEST(Transitions, EveryPhaseEventPairAnswersAsSpecified) {
  int pairs = 0, moves = 0;
  for (int p = 0; p < kNumPhases; ++p)
    for (int e = 0; e < kNumEvents; ++e) {
      const Phase from = static_cast<Phase>(p);
      const Event ev = static_cast<Event>(e);
      const Phase to = next_phase(from, ev);
      EXPECT_EQ(to, specified(from, ev)) << to_string(from) << " on " << to_string(ev) << " went to " << to_string(to);
      ++pairs;
      moves += to != from;
    }
  EXPECT_EQ(pairs, 10 * 18);
  EXPECT_EQ(moves, 29);  // the edges of docs/executive.md's diagram
}

TEST(Transitions, FaultIsReachableFromEveryPhaseAndLeftOnlyByReset) {
  for (int p = 0; p < kNumPhases; ++p) {
    const Phase from = static_cast<Phase>(p);
    if (from == Phase::kFault) continue;
    EXPECT_EQ(next_phase(from, Event::kFaultDetected), Phase::kFault) << to_string(from);
  }
  for (int e = 0; e < kNumEvents; ++e) {
    const Event ev = static_cast<Event>(e);
    EXPECT_EQ(next_phase(Phase::kFault, ev), ev == Event::kReset ? Phase::kPassive : Phase::kFault) << to_string(ev);
  }
}

TEST(Transitions, RequestsOutsideTheirPhaseAreIgnored) {
  // A jump request is only honoured in Stance, a start only in Passive, a reset only in Fault.
  for (int p = 0; p < kNumPhases; ++p) {
    const Phase from = static_cast<Phase>(p);
    if (from != Phase::kStance) {
      EXPECT_EQ(next_phase(from, Event::kJump), from) << to_string(from);
    }
    if (from != Phase::kPassive) {
      EXPECT_EQ(next_phase(from, Event::kStart), from) << to_string(from);
    }
    if (from != Phase::kFault) {
      EXPECT_EQ(next_phase(from, Event::kReset), from) << to_string(from);
    }
  }
}

TEST(Transitions, OutOfRangeValuesGoToFault) {
  EXPECT_EQ(next_phase(static_cast<Phase>(kNumPhases), Event::kNone), Phase::kFault);
  EXPECT_EQ(next_phase(Phase::kStance, static_cast<Event>(kNumEvents)), Phase::kFault);
}

TEST(Transitions, EveryValueHasADistinctName) {
  std::set<std::string> phases, events, faults;
  for (int p = 0; p < kNumPhases; ++p) phases.insert(to_string(static_cast<Phase>(p)));
  for (int e = 0; e < kNumEvents; ++e) events.insert(to_string(static_cast<Event>(e)));
  for (int f = 0; f <= static_cast<int>(FaultCode::kStancePlacementRefused); ++f)
    faults.insert(to_string(static_cast<FaultCode>(f)));
  EXPECT_EQ(phases.size(), static_cast<std::size_t>(kNumPhases));
  EXPECT_EQ(events.size(), static_cast<std::size_t>(kNumEvents));
  EXPECT_EQ(faults.size(), static_cast<std::size_t>(FaultCode::kStancePlacementRefused) + 1);
  EXPECT_EQ(phases.count("?") + events.count("?") + faults.count("?"), 0u);
}

}  // namespace
}  // namespace springbok::fsm
