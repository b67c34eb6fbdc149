#include "springbok/estimation/contact_detector.hpp"

namespace springbok::estimation {

ContactEdge ContactDetector::update(double normal_force_n, bool touchdown_gate, bool liftoff_gate) {
  raw_edge_ = ContactEdge::kNone;
  if (!raw_ && normal_force_n > c_.attach_n) {
    raw_ = true;
    raw_edge_ = ContactEdge::kTouchdown;
  } else if (raw_ && normal_force_n < c_.release_n) {
    raw_ = false;
    raw_edge_ = ContactEdge::kLiftoff;
  }
  // The gated belief has its own hysteresis on the same thresholds, so an edge the
  // gate held back is taken as soon as the gate opens if the force still says so.
  if (!contact_ && touchdown_gate && normal_force_n > c_.attach_n) {
    contact_ = true;
    return ContactEdge::kTouchdown;
  }
  if (contact_ && liftoff_gate && normal_force_n < c_.release_n) {
    contact_ = false;
    return ContactEdge::kLiftoff;
  }
  return ContactEdge::kNone;
}

}  // namespace springbok::estimation
