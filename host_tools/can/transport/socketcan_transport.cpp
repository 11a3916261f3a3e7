#include "host_tools/can/transport/socketcan_transport.hpp"

#include <linux/can.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <sys/time.h>
#include <time.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <utility>

namespace comanip::host_can {
namespace {

constexpr int kMaxSkipsPerCall = 1000;  // a flood of foreign frames cannot hold receive() forever

std::string hex(unsigned v) {
  char s[16];
  std::snprintf(s, sizeof s, "0x%03X", v);
  return s;
}

std::string up_hint(const std::string& iface) {
  return "ip link set " + iface + " type can bitrate 1000000 && ip link set " + iface + " up";
}

OpenResult open_error(OpenError error, std::string message) {
  OpenResult r;
  r.error = error;
  r.message = std::move(message);
  return r;
}

bool is_closed_errno(int err) {
  return err == EPIPE || err == ECONNRESET || err == ENOTCONN || err == ENETDOWN || err == ENODEV || err == ENXIO;
}

}  // namespace

OpenResult open_socketcan(const std::string& iface) {
  if (iface.empty() || iface.size() >= IFNAMSIZ) {
    return open_error(OpenError::kNoSuchInterface, "'" + iface + "' is not an interface name (1 to " +
                                                       std::to_string(IFNAMSIZ - 1) + " characters): ip link show");
  }
  UniqueFd fd(::socket(PF_CAN, SOCK_RAW | SOCK_CLOEXEC, CAN_RAW));
  if (!fd.valid()) {
    const int err = errno;
    if (err == EAFNOSUPPORT || err == EPROTONOSUPPORT || err == ESOCKTNOSUPPORT) {
      return open_error(OpenError::kNoCanSupport,
                        "this kernel has no SocketCAN (AF_CAN): socket(PF_CAN, SOCK_RAW, CAN_RAW) failed with " +
                            errno_text(err) +
                            "; load it (modprobe can_raw) where the kernel has it, or reach the bus through a "
                            "socketcand server instead: use --socketcand HOST:PORT (comanip-sim serves one)");
    }
    return open_error(OpenError::kNoCanSupport, "could not open a CAN socket: " + errno_text(err));
  }

  ifreq ifr{};
  std::memcpy(ifr.ifr_name, iface.c_str(), iface.size() + 1);
  if (::ioctl(fd.get(), SIOCGIFINDEX, &ifr) < 0) {
    const int err = errno;
    if (err == ENODEV) {
      return open_error(OpenError::kNoSuchInterface,
                        "no CAN interface '" + iface + "': ip link show; " + up_hint(iface));
    }
    return open_error(OpenError::kNoSuchInterface, "cannot look up interface '" + iface + "': " + errno_text(err));
  }
  const int ifindex = ifr.ifr_ifindex;
  if (::ioctl(fd.get(), SIOCGIFFLAGS, &ifr) == 0 && (ifr.ifr_flags & IFF_UP) == 0) {
    return open_error(OpenError::kNoSuchInterface, "CAN interface '" + iface + "' is down: " + up_hint(iface));
  }

  // Our own frames back would look like a second host on the bus.
  const int off = 0;
  ::setsockopt(fd.get(), SOL_CAN_RAW, CAN_RAW_RECV_OWN_MSGS, &off, sizeof off);

  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = ifindex;
  if (::bind(fd.get(), reinterpret_cast<const sockaddr*>(&addr), sizeof addr) < 0) {
    const int err = errno;
    if (err == ENODEV) {
      return open_error(OpenError::kNoSuchInterface,
                        "'" + iface + "' is not a CAN interface: ip -details link show " + iface);
    }
    return open_error(OpenError::kNoSuchInterface, "cannot bind to CAN interface '" + iface + "': " + errno_text(err));
  }
  OpenResult r;
  r.transport = std::make_unique<SocketCanTransport>(std::move(fd), "socketcan " + iface);
  return r;
}

SocketCanTransport::SocketCanTransport(UniqueFd fd, std::string description)
    : fd_(std::move(fd)), description_(std::move(description)) {
  set_nonblocking(fd_.get());
  const int on = 1;
  ::setsockopt(fd_.get(), SOL_SOCKET, SO_TIMESTAMP, &on, sizeof on);  // best effort: else CLOCK_REALTIME
}

TransportStatus SocketCanTransport::fail(TransportStatus status, std::string message) {
  last_error_ = std::move(message);
  return status;
}

std::uint64_t SocketCanTransport::skipped_frames() const {
  return counters_.extended + counters_.remote + counters_.error_frames + counters_.too_long + counters_.wrong_size;
}

TransportStatus SocketCanTransport::send(const can::CanFrame& frame) {
  if (frame.id > can::kMaxStandardId) {
    return fail(TransportStatus::kError, "not sent: id " + hex(frame.id) + " is over 0x7FF; the comanip bus uses 11-bit ids only");
  }
  if (frame.len > 8) {
    return fail(TransportStatus::kError,
                "not sent: length " + std::to_string(frame.len) + " is over 8 bytes (classic CAN)");
  }
  can_frame cf{};
  cf.can_id = frame.id;
  cf.len = frame.len;
  std::memcpy(cf.data, frame.data.data(), frame.len);

  const std::int64_t deadline = deadline_after(send_retry_ms_);
  for (;;) {
    const ssize_t n = ::send(fd_.get(), &cf, sizeof cf, MSG_NOSIGNAL | MSG_DONTWAIT);
    if (n == static_cast<ssize_t>(sizeof cf)) {
      ++counters_.sent;
      return TransportStatus::kOk;
    }
    if (n >= 0) return fail(TransportStatus::kError, description_ + ": short write of a CAN frame");
    const int err = errno;
    if (err == EINTR) continue;
    if (err == ENOBUFS || err == EAGAIN) {
      // The interface's queue is full. A CAN socket does not wake poll(POLLOUT) for that, so
      // retry on a short sleep until the deadline.
      if (monotonic_ms() >= deadline) {
        return fail(TransportStatus::kError,
                    description_ + ": not sent, the transmit queue stayed full for " + std::to_string(send_retry_ms_) +
                        " ms (" + errno_text(err) +
                        "): the bus is congested or no node acknowledges (is a board connected and powered? the "
                        "bitrate right? ip -details -statistics link show)");
      }
      const timespec ms{0, 1000000};
      ::nanosleep(&ms, nullptr);
      continue;
    }
    if (is_closed_errno(err)) return fail(TransportStatus::kClosed, description_ + ": " + errno_text(err));
    return fail(TransportStatus::kError, description_ + ": send failed: " + errno_text(err));
  }
}

TransportStatus SocketCanTransport::receive(StampedFrame& out, int timeout_ms) {
  const std::int64_t deadline = deadline_after(timeout_ms);
  int skips = 0;
  for (;;) {
    // Room for a CAN FD frame, so that one is recognised by its size rather than truncated.
    alignas(canfd_frame) unsigned char buf[sizeof(canfd_frame)];
    alignas(cmsghdr) unsigned char control[CMSG_SPACE(sizeof(timeval)) + 64];
    iovec iov{buf, sizeof buf};
    msghdr msg{};
    msg.msg_iov = &iov;
    msg.msg_iovlen = 1;
    msg.msg_control = control;
    msg.msg_controllen = sizeof control;
    const ssize_t n = ::recvmsg(fd_.get(), &msg, MSG_DONTWAIT);
    if (n < 0) {
      const int err = errno;
      if (err == EINTR) continue;
      if (err == EAGAIN) {
        const WaitResult w = wait_until(fd_.get(), POLLIN, deadline);
        if (w == WaitResult::kTimeout) return TransportStatus::kTimeout;
        if (w == WaitResult::kError) return fail(TransportStatus::kError, description_ + ": poll: " + errno_text(errno));
        continue;
      }
      if (is_closed_errno(err)) return fail(TransportStatus::kClosed, description_ + ": " + errno_text(err));
      return fail(TransportStatus::kError, description_ + ": receive failed: " + errno_text(err));
    }
    if (n == 0) return fail(TransportStatus::kClosed, description_ + ": the other end closed");

    can_frame cf{};
    bool skip = true;
    if (n != static_cast<ssize_t>(sizeof cf) || (msg.msg_flags & MSG_TRUNC) != 0) {
      ++counters_.wrong_size;
    } else {
      std::memcpy(&cf, buf, sizeof cf);
      if ((cf.can_id & CAN_ERR_FLAG) != 0) {
        ++counters_.error_frames;
      } else if ((cf.can_id & CAN_RTR_FLAG) != 0) {
        ++counters_.remote;
      } else if ((cf.can_id & CAN_EFF_FLAG) != 0) {
        ++counters_.extended;
      } else if (cf.len > 8) {
        ++counters_.too_long;
      } else {
        skip = false;
      }
    }
    if (skip) {
      if (++skips >= kMaxSkipsPerCall && monotonic_ms() >= deadline) return TransportStatus::kTimeout;
      continue;
    }

    out.frame = can::CanFrame{};
    out.frame.id = static_cast<std::uint16_t>(cf.can_id & CAN_SFF_MASK);
    out.frame.len = cf.len;
    std::memcpy(out.frame.data.data(), cf.data, cf.len);
    out.time_s = -1.0;
    for (cmsghdr* c = CMSG_FIRSTHDR(&msg); c != nullptr; c = CMSG_NXTHDR(&msg, c)) {
      if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SCM_TIMESTAMP && c->cmsg_len >= CMSG_LEN(sizeof(timeval))) {
        timeval tv{};
        std::memcpy(&tv, CMSG_DATA(c), sizeof tv);
        out.time_s = static_cast<double>(tv.tv_sec) + static_cast<double>(tv.tv_usec) * 1e-6;
      }
    }
    if (out.time_s < 0.0) out.time_s = realtime_s();
    ++counters_.received;
    return TransportStatus::kOk;
  }
}

}  // namespace comanip::host_can
