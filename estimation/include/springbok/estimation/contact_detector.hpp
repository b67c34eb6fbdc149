#pragma once
// Touchdown and lift-off from the observer's ground-force estimate: a Schmitt trigger
// (attach above attach_n, release below release_n: the authors' 60 N / 50 N on the
// hardware), each edge accepted only inside its gate (the executive supplies them
// from the kinematics and the expected impact time). The raw (ungated) trigger is kept
// apart so that tests can count what the gates removed.
namespace springbok::estimation {

struct ContactDetectorConfig {
  double attach_n = 60;
  double release_n = 50;
};

enum class ContactEdge : unsigned char { kNone, kTouchdown, kLiftoff };

class ContactDetector {
 public:
  explicit ContactDetector(const ContactDetectorConfig& c) : c_(c) {}
  /// Sets the belief without an edge (e.g. standing at start).
  void reset(bool contact) { contact_ = raw_ = contact; }
  /// `touchdown_gate` / `liftoff_gate`: whether an edge of that kind is plausible now.
  ContactEdge update(double normal_force_n, bool touchdown_gate, bool liftoff_gate);
  bool contact() const { return contact_; }
  /// The trigger without gates (for tests: what the gates removed).
  bool raw_contact() const { return raw_; }
  ContactEdge raw_edge() const { return raw_edge_; }

 private:
  ContactDetectorConfig c_;
  bool contact_ = true;
  bool raw_ = true;
  ContactEdge raw_edge_ = ContactEdge::kNone;
};

}  // namespace springbok::estimation
