// The events at the integrator's roots and the contact-mode resolution wherever the
// state or the command jumps (docs/sim.md, "Events").
#include "run_loop.hpp"

namespace springbok::sim::detail {

using model::Vec2;

// Painlevé jam: sliding in the direction the forces ask for has no consistent
// contact force (normal gain <= 0). As model::impact_coulomb does for an impact jam,
// the contact sticks: the sticking impulse stops the tip (zero when it is already
// still), the loss goes to the ledger, and the stick phase holds the tip.
void RunLoop::jam(double t, Phase before) {
  const LegState st = state();
  const model::ImpactResult ir = model::impact_sticking(s_.m, st.q, st.v);
  LegState post = st;
  post.v = ir.v_plus;
  set_state(post);
  discrete_.impact_loss_j += ir.energy_lost_j;
  model::Kinematics k;
  model::forward_kinematics<double>(s_.m, post.q, post.v, k);
  s_.phase = Phase::kStick;
  s_.anchor = Vec2(k.tip.x(), s_.cfg.ground_height_m);
  Event& ev = add_event(t, EventKind::kJam, before, st);
  ev.v_plus = ir.v_plus;
  ev.impulse_ns = ir.impulse_ns;
  ev.energy_lost_j = ir.energy_lost_j;
}

// Enters sliding with direction sigma, or jams (see above); true when sliding.
bool RunLoop::slide_or_jam(double t, double sigma, Phase before, EventKind kind) {
  if (s_.slide_normal_gain(state(), sigma) > 0.0) {
    s_.slide_sigma = sigma;
    s_.phase = Phase::kSlide;
    add_event(t, kind, before, state());
    return true;
  }
  jam(t, before);
  return false;
}

// Makes the contact phase consistent with its forces (LegDynamics::contact_mode): after a
// touchdown's impact map, a slide's stop, a slip or a jam, and after every tick's
// command (the contact force jumps with it, and roots only see sign changes inside a
// segment). A change is an event: lift-off, a slide (of kind `slide_kind`) or a jam.
// Lifting off only where the free tip accelerates away (not wherever the sticking
// force would pull) is what keeps a touchdown from being followed by a lift-off and
// a new touchdown at the same instant, over and over (Zeno).
void RunLoop::resolve_contact(double t, Phase before, EventKind slide_kind) {
  for (int pass = 0; pass < 2; ++pass) {
    if (s_.phase != Phase::kStick && s_.phase != Phase::kSlide) return;
    const bool at_rest = s_.phase == Phase::kStick;
    const ContactMode mode = s_.contact_mode(state(), at_rest, s_.slide_sigma);
    switch (mode) {
      case ContactMode::kFree:
        s_.phase = Phase::kFlight;
        s_.touchdown_root_depth_m = s_.liftoff_root_depth_m();
        add_event(t, EventKind::kLiftoff, before, state());
        return;
      case ContactMode::kStick:
      case ContactMode::kSlide: return;  // consistent as it is
      case ContactMode::kSlideNegative:
      case ContactMode::kSlidePositive:
        s_.slide_sigma = mode == ContactMode::kSlideNegative ? -1.0 : 1.0;
        s_.phase = Phase::kSlide;
        add_event(t, slide_kind, before, state());
        return;
      case ContactMode::kJam:
        // At rest with no consistent mode the tip stays stuck (the tangential impulse
        // that a jam is holds it); a slide with none is stopped, then resolved at rest.
        if (at_rest) return;
        jam(t, before);
        before = Phase::kStick;
        break;
    }
  }
}

// Handles the roots the integrator found at t; returns false when the run must end.
bool RunLoop::handle_roots(double t) {
  int found[kNumRoots] = {};
  integ_.root_info(found);
  // The current clamp engaging or releasing is a kink of the right-hand side, not
  // an event of the leg: the caller restarts the integrator there, nothing else.
  if (found[kRootCurrentHip] != 0 || found[kRootCurrentKnee] != 0) ++r_.stats.current_limit_switches;
  bool any_event = false;
  for (int i = 0; i < kRootCurrentHip; ++i) any_event |= found[i] != 0;
  if (!any_event) return true;
  const LegState st = state();
  const int n_events_before = static_cast<int>(r_.events.size());
  make_row(t, n_events_before);
  // Run-ending contacts first.
  const struct {
    int root;
    EventKind kind;
    Termination term;
  } ends[] = {{kRootKnee, EventKind::kKneeGround, Termination::kKneeGround},
              {kRootHip, EventKind::kHipGround, Termination::kHipGround},
              {kRootGuide, EventKind::kGuideEnd, Termination::kGuideEnd}};
  for (const auto& en : ends) {
    if (found[en.root] != 0) {
      add_event(t, en.kind, s_.phase, st);
      r_.termination = en.term;
      return false;
    }
  }
  const int stops[4] = {kRootHipMax, kRootHipMin, kRootKneeMax, kRootKneeMin};
  for (int i = 0; i < 4; ++i) {
    if (found[stops[i]] != 0) {
      Event& ev = add_event(t, EventKind::kEndStop, s_.phase, st);
      ev.joint = i / 2;
      ++r_.end_stop_hits;
    }
  }
  bool changed = false;
  const Phase before = s_.phase;
  if (found[kRootPrimary] != 0) {
    changed = true;
    switch (s_.phase) {
      case Phase::kFlight:
        if (s_.cfg.contact.model == ContactModel::kCompliant) {
          s_.phase = Phase::kCompliant;
          add_event(t, EventKind::kContactStart, before, st);
        } else {
          changed = touch_down(t, st);
        }
        break;
      case Phase::kCompliant:
        s_.phase = Phase::kFlight;
        add_event(t, EventKind::kContactEnd, before, st);
        break;
      case Phase::kStick:
      case Phase::kSlide:
        s_.phase = Phase::kFlight;
        s_.touchdown_root_depth_m = s_.liftoff_root_depth_m();
        add_event(t, EventKind::kLiftoff, before, st);
        break;
      case Phase::kClamped: break;  // its primary root is constant (never found)
    }
  } else if (s_.phase == Phase::kStick && (found[kRootSecond] != 0 || found[kRootThird] != 0)) {
    changed = true;
    // mu fn - ft = 0: the ground pushes +x at the cone's limit, the tip slides -x.
    slide_or_jam(t, found[kRootSecond] != 0 ? -1.0 : 1.0, before, EventKind::kSlip);
    resolve_contact(t, s_.phase, EventKind::kSlip);
  } else if (s_.phase == Phase::kSlide && found[kRootThird] != 0) {
    changed = true;
    jam(t, before);  // the slide's normal gain reached zero: Painlevé
    resolve_contact(t, Phase::kStick, EventKind::kSlip);
  } else if (s_.phase == Phase::kSlide && found[kRootSecond] != 0) {
    changed = true;
    // The sliding velocity is zero: stick if the cone holds the sticking force.
    model::Kinematics k;
    model::forward_kinematics<double>(s_.m, st.q, st.v, k);
    s_.phase = Phase::kStick;
    s_.anchor = Vec2(k.tip.x(), s_.cfg.ground_height_m);
    LegState p = st;
    discrete_.projection_loss_j += s_.project(p);
    set_state(p);
    // Stick if the cone holds the sticking force, else slide back (or lift off).
    const std::size_t n_events = r_.events.size();
    resolve_contact(t, before, EventKind::kSlideReversal);
    if (s_.phase == Phase::kStick && r_.events.size() == n_events) add_event(t, EventKind::kStick, before, p);
  }
  if (changed) make_row(t, n_events_before);
  // A root that made no event (a grazing touch) leaves no row naming an event: the
  // row made above would name the next event still to come.
  if (options_.record_log && static_cast<int>(r_.events.size()) == n_events_before) r_.log.pop_back();
  if (static_cast<int>(r_.events.size()) > s_.cfg.max_events) {
    r_.termination = Termination::kTooManyEvents;
    return false;
  }
  return true;
}

// A touchdown root in flight (rigid contact): the impact map, then the stance's
// consistent mode. The tip touching the ground without approaching it is no impact.
bool RunLoop::touch_down(double t, const LegState& st) {
  model::Kinematics k_minus;
  model::forward_kinematics<double>(s_.m, st.q, st.v, k_minus);
  if (!((k_minus.J_tip * st.v).y() < 0.0)) {
    // The tip touches the ground without approaching it (a grazing root at a
    // lift-off point, where tip height, normal speed and acceleration are all
    // ~0): no impact, the flight goes on. Applying the impact map here would
    // stop a sliding tip with a tangential impulse out of nothing, and lift it
    // off again at once, over and over.
    ++r_.stats.grazing_touches;
    return false;
  }
  const model::ImpactResult ir = s_.impact(st);
  LegState post = st;
  post.v = ir.v_plus;
  set_state(post);
  discrete_.impact_loss_j += ir.energy_lost_j;
  model::Kinematics k;
  model::forward_kinematics<double>(s_.m, post.q, post.v, k);
  const double vt = (k.J_tip * post.v).x();
  if (ir.sliding && vt != 0.0) {
    s_.phase = Phase::kSlide;
    s_.slide_sigma = vt > 0 ? 1.0 : -1.0;
  } else {
    s_.phase = Phase::kStick;
    s_.anchor = Vec2(k.tip.x(), s_.cfg.ground_height_m);
  }
  Event& ev = add_event(t, EventKind::kTouchdown, Phase::kFlight, st);
  ev.v_plus = ir.v_plus;
  ev.impulse_ns = ir.impulse_ns;
  ev.energy_lost_j = ir.energy_lost_j;
  ev.sliding = ir.sliding;
  resolve_contact(t, s_.phase, EventKind::kSlip);  // a Painleve slide jams there
  return true;
}

}  // namespace springbok::sim::detail
