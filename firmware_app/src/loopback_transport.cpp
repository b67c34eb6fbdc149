#include "springbok/firmware_app/loopback_transport.hpp"

namespace springbok::firmware_app {

LoopbackTransport::LoopbackTransport(std::size_t capacity, std::string interface_name)
    : to_drives_(capacity), to_host_(capacity), name_(std::move(interface_name)) {}

bool LoopbackTransport::send(const CanFrame& frame) {
  if (fail_sends_ > 0) {
    --fail_sends_;
    ++counters_.tx_enobufs;
    return false;
  }
  if (to_drives_count_ == to_drives_.size()) {
    ++counters_.tx_enobufs;
    return false;
  }
  to_drives_[(to_drives_head_ + to_drives_count_) % to_drives_.size()] = frame;
  ++to_drives_count_;
  ++counters_.frames_sent;
  return true;
}

std::size_t LoopbackTransport::receive(std::span<RxFrame> out) {
  std::size_t n = 0;
  while (n < out.size() && to_host_count_ > 0) {
    out[n] = to_host_[to_host_head_];
    if (out[n].is_error)
      ++counters_.error_events;
    else
      ++counters_.frames_received;
    to_host_head_ = (to_host_head_ + 1) % to_host_.size();
    --to_host_count_;
    ++n;
  }
  return n;
}

std::vector<CanFrame> LoopbackTransport::take_sent() {
  std::vector<CanFrame> out;
  out.reserve(to_drives_count_);
  while (to_drives_count_ > 0) {
    out.push_back(to_drives_[to_drives_head_]);
    to_drives_head_ = (to_drives_head_ + 1) % to_drives_.size();
    --to_drives_count_;
  }
  return out;
}

bool LoopbackTransport::inject(const RxFrame& item) {
  if (to_host_count_ == to_host_.size()) {
    ++counters_.rx_overflow;
    return false;
  }
  to_host_[(to_host_head_ + to_host_count_) % to_host_.size()] = item;
  ++to_host_count_;
  return true;
}

}  // namespace springbok::firmware_app
