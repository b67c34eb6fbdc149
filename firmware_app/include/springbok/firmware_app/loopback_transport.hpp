#pragma once
// In-process bus for tests: what the host sends waits in a queue for the test's fake
// drives (`take_sent`), and what they answer waits for the host (`inject`). Fixed
// capacity, no allocation after construction, single-threaded.
#include <cstddef>
#include <functional>
#include <vector>

#include "springbok/firmware_app/transport.hpp"

namespace springbok::firmware_app {

class LoopbackTransport final : public Transport {
 public:
  explicit LoopbackTransport(std::size_t capacity = 1024, std::string interface_name = "can0");

  bool send(const CanFrame& frame) override;
  std::size_t receive(std::span<RxFrame> out) override;
  /// Lets the far side run (`set_peer`) and reports whether something is waiting.
  bool wait_readable(std::int64_t /*timeout_us*/) override {
    if (peer_) peer_();
    return to_host_count_ > 0;
  }
  const TransportCounters& counters() const override { return counters_; }
  const std::string& interface_name() const override { return name_; }
  std::string describe() const override { return "loopback (in-process) " + name_; }

  // The far side (the test's drives).
  /// Frames the host sent since the last call, oldest first.
  std::vector<CanFrame> take_sent();
  /// A frame (or error event) for the host's next receive; false if the queue is full.
  bool inject(const RxFrame& item);
  bool inject_frame(const CanFrame& frame) { return inject(RxFrame{frame, false, 0}); }
  bool inject_error(std::uint32_t classes) { return inject(RxFrame{CanFrame{}, true, classes}); }
  /// Makes the next `n` sends fail as a full SocketCAN queue would (ENOBUFS).
  void fail_next_sends(int n) { fail_sends_ = n; }
  /// Called by wait_readable: a single-threaded test's drives answer there.
  void set_peer(std::function<void()> peer) { peer_ = std::move(peer); }

 private:
  std::vector<CanFrame> to_drives_;
  std::size_t to_drives_head_ = 0, to_drives_count_ = 0;
  std::vector<RxFrame> to_host_;
  std::size_t to_host_head_ = 0, to_host_count_ = 0;
  int fail_sends_ = 0;
  std::function<void()> peer_;
  TransportCounters counters_;
  std::string name_;
};

}  // namespace springbok::firmware_app
