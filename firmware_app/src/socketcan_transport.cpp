#include "springbok/firmware_app/socketcan_transport.hpp"

#include <cerrno>
#include <cstring>

#include <fcntl.h>
#include <libsocketcan.h>
#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/netlink.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <sys/time.h>
#include <unistd.h>

namespace springbok::firmware_app {

static_assert(bus_error::kTxTimeout == CAN_ERR_TX_TIMEOUT && bus_error::kBusOff == CAN_ERR_BUSOFF &&
                  bus_error::kController == CAN_ERR_CRTL && bus_error::kNoAck == CAN_ERR_ACK &&
                  bus_error::kRestarted == CAN_ERR_RESTARTED && bus_error::kErrorFlag == CAN_ERR_FLAG,
              "our error classes are Linux's");

const char* to_string(CanState s) {
  switch (s) {
    case CanState::kErrorActive: return "error-active";
    case CanState::kErrorWarning: return "error-warning";
    case CanState::kErrorPassive: return "error-passive";
    case CanState::kBusOff: return "bus-off";
    case CanState::kStopped: return "stopped";
    case CanState::kSleeping: return "sleeping";
    case CanState::kUnknown: return "unknown";
  }
  return "unknown";
}

namespace {
void check(int rc, const std::string& iface, const char* call) {
  if (rc != 0) throw TransportError("CAN interface " + iface + ": " + call + " failed (libsocketcan; needs the interface to exist and CAP_NET_ADMIN)");
}
}  // namespace

void CanInterface::set_bitrate(std::uint32_t bitrate_bps) const { check(can_set_bitrate(name.c_str(), bitrate_bps), name, "can_set_bitrate"); }
void CanInterface::start() const { check(can_do_start(name.c_str()), name, "can_do_start"); }
void CanInterface::stop() const { check(can_do_stop(name.c_str()), name, "can_do_stop"); }
void CanInterface::restart() const { check(can_do_restart(name.c_str()), name, "can_do_restart"); }
CanState CanInterface::state() const {
  int s = -1;
  if (can_get_state(name.c_str(), &s) != 0) return CanState::kUnknown;
  switch (s) {
    case CAN_STATE_ERROR_ACTIVE: return CanState::kErrorActive;
    case CAN_STATE_ERROR_WARNING: return CanState::kErrorWarning;
    case CAN_STATE_ERROR_PASSIVE: return CanState::kErrorPassive;
    case CAN_STATE_BUS_OFF: return CanState::kBusOff;
    case CAN_STATE_STOPPED: return CanState::kStopped;
    case CAN_STATE_SLEEPING: return CanState::kSleeping;
    default: return CanState::kUnknown;
  }
}

bool af_can_available(std::string* why) {
  const int s = ::socket(PF_CAN, SOCK_RAW, CAN_RAW);
  if (s < 0) {
    if (why) *why = std::string("socket(PF_CAN, SOCK_RAW, CAN_RAW) failed: ") + std::strerror(errno) + " (errno " + std::to_string(errno) + "): this kernel has no AF_CAN";
    return false;
  }
  ::close(s);
  return true;
}

std::unique_ptr<SocketCanTransport> SocketCanTransport::open(const SocketCanOptions& o) {
  const int fd = ::socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
  if (fd < 0) {
    const int e = errno;
    throw TransportError("socketcan " + o.interface + ": socket(PF_CAN, SOCK_RAW, CAN_RAW): " + std::strerror(e) +
                         (e == EAFNOSUPPORT ? " (this kernel has no AF_CAN: use --transport socketcand:HOST:PORT:BUS)" : ""));
  }
  auto fail = [&](const std::string& what) {
    const int e = errno;
    ::close(fd);
    throw TransportError("socketcan " + o.interface + ": " + what + ": " + std::strerror(e));
  };
  ifreq ifr{};
  if (o.interface.size() >= IFNAMSIZ) fail("interface name too long");
  std::strncpy(ifr.ifr_name, o.interface.c_str(), IFNAMSIZ - 1);
  if (ioctl(fd, SIOCGIFINDEX, &ifr) < 0) fail("SIOCGIFINDEX (no such interface?)");
  if (!o.receive_ids.empty()) {
    std::vector<can_filter> filters;
    for (std::uint32_t id : o.receive_ids) filters.push_back(can_filter{id, CAN_SFF_MASK | CAN_EFF_FLAG | CAN_RTR_FLAG});
    if (setsockopt(fd, SOL_CAN_RAW, CAN_RAW_FILTER, filters.data(), static_cast<socklen_t>(filters.size() * sizeof(can_filter))) < 0)
      fail("CAN_RAW_FILTER");
  }
  const can_err_mask_t mask = o.error_mask;
  if (setsockopt(fd, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &mask, sizeof mask) < 0) fail("CAN_RAW_ERR_FILTER");
  const int one = 1;
  if (setsockopt(fd, SOL_SOCKET, SO_TIMESTAMP, &one, sizeof one) < 0) fail("SO_TIMESTAMP");
  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = ifr.ifr_ifindex;
  if (bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) < 0) fail("bind");
  return std::unique_ptr<SocketCanTransport>(new SocketCanTransport(fd, o));
}

SocketCanTransport::~SocketCanTransport() { ::close(fd_); }

bool SocketCanTransport::send(const CanFrame& frame) {
  can_frame f{};
  f.can_id = frame.id & CAN_SFF_MASK;
  f.can_dlc = frame.dlc > 8 ? 8 : frame.dlc;
  std::memcpy(f.data, frame.data.data(), 8);
  while (true) {
    const ssize_t w = ::write(fd_, &f, sizeof f);
    if (w == static_cast<ssize_t>(sizeof f)) {
      ++counters_.frames_sent;
      return true;
    }
    if (w < 0 && errno == EINTR) continue;
    // ENOBUFS: the interface's TX queue (10 frames by default) is full; it fails at
    // once rather than blocking. EAGAIN: the socket's own buffer is full.
    if (w < 0 && errno == ENOBUFS)
      ++counters_.tx_enobufs;
    else if (w < 0 && (errno == EAGAIN || errno == EWOULDBLOCK))
      ++counters_.tx_eagain;
    else
      ++counters_.tx_failed;
    return false;
  }
}

std::size_t SocketCanTransport::receive(std::span<RxFrame> out) {
  std::size_t n = 0;
  while (n < out.size()) {
    can_frame f{};
    iovec iov{&f, sizeof f};
    alignas(cmsghdr) char control[CMSG_SPACE(sizeof(timeval))];
    msghdr msg{};
    msg.msg_iov = &iov;
    msg.msg_iovlen = 1;
    msg.msg_control = control;
    msg.msg_controllen = sizeof control;
    const ssize_t r = ::recvmsg(fd_, &msg, MSG_DONTWAIT);
    if (r < 0) {
      if (errno == EINTR) continue;
      break;  // EAGAIN: nothing more now
    }
    if (r != static_cast<ssize_t>(sizeof f)) {
      ++counters_.rx_malformed;
      continue;
    }
    for (cmsghdr* c = CMSG_FIRSTHDR(&msg); c; c = CMSG_NXTHDR(&msg, c))
      if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SO_TIMESTAMP) {
        timeval tv;
        std::memcpy(&tv, CMSG_DATA(c), sizeof tv);
        last_timestamp_us_ = static_cast<std::int64_t>(tv.tv_sec) * 1000000 + tv.tv_usec;
      }
    if (f.can_id & CAN_ERR_FLAG) {
      out[n++] = RxFrame{CanFrame{}, true, f.can_id & CAN_ERR_MASK};
      ++counters_.error_events;
      continue;
    }
    if (f.can_id & (CAN_EFF_FLAG | CAN_RTR_FLAG)) {
      ++counters_.rx_malformed;  // no extended or remote frames on this bus
      continue;
    }
    RxFrame item;
    item.frame.id = f.can_id & CAN_SFF_MASK;
    item.frame.dlc = f.can_dlc > 8 ? 8 : f.can_dlc;
    std::memcpy(item.frame.data.data(), f.data, 8);
    out[n++] = item;
    ++counters_.frames_received;
  }
  return n;
}

bool SocketCanTransport::wait_readable(std::int64_t timeout_us) {
  pollfd p{fd_, POLLIN, 0};
  return poll(&p, 1, static_cast<int>(timeout_us / 1000)) > 0;
}

}  // namespace springbok::firmware_app
