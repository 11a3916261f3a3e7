#include "host_tools/can/transport/posix_fd.hpp"

#include <fcntl.h>
#include <poll.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <ctime>

namespace comanip::host_can {

UniqueFd& UniqueFd::operator=(UniqueFd&& o) noexcept {
  if (this != &o) reset(o.release());
  return *this;
}

void UniqueFd::reset(int fd) {
  // close() is not retried on EINTR: on Linux the descriptor is released whatever it returns.
  if (fd_ >= 0) ::close(fd_);
  fd_ = fd;
}

std::int64_t monotonic_ms() {
  timespec ts{};
  ::clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000 + ts.tv_nsec / 1000000;
}

double realtime_s() {
  timespec ts{};
  ::clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<double>(ts.tv_sec) + static_cast<double>(ts.tv_nsec) * 1e-9;
}

WaitResult wait_until(int fd, short events, std::int64_t deadline_ms, short* revents) {
  for (;;) {
    const std::int64_t left = deadline_ms - monotonic_ms();
    pollfd p{fd, events, 0};
    const int r = ::poll(&p, 1, left > 0 ? static_cast<int>(left) : 0);
    if (r > 0) {
      if (revents != nullptr) *revents = p.revents;
      return WaitResult::kReady;
    }
    if (r == 0) {
      if (monotonic_ms() >= deadline_ms) return WaitResult::kTimeout;
      continue;  // poll's rounding woke us a little early
    }
    if (errno != EINTR) return WaitResult::kError;
  }
}

namespace {
const char* errno_name(int err) {
  switch (err) {
    case ECONNREFUSED: return "ECONNREFUSED";
    case ETIMEDOUT: return "ETIMEDOUT";
    case EHOSTUNREACH: return "EHOSTUNREACH";
    case ENETUNREACH: return "ENETUNREACH";
    case ECONNRESET: return "ECONNRESET";
    case EPIPE: return "EPIPE";
    case ENOBUFS: return "ENOBUFS";
    case EAGAIN: return "EAGAIN";
    case ENODEV: return "ENODEV";
    case ENETDOWN: return "ENETDOWN";
    case EAFNOSUPPORT: return "EAFNOSUPPORT";
    case EPROTONOSUPPORT: return "EPROTONOSUPPORT";
    case EADDRINUSE: return "EADDRINUSE";
    case EACCES: return "EACCES";
    case EPERM: return "EPERM";
    default: return nullptr;
  }
}
}  // namespace

std::string errno_text(int err) {
  std::string s = std::strerror(err);
  if (const char* name = errno_name(err)) s += std::string(" (") + name + ")";
  return s;
}

bool set_nonblocking(int fd) {
  const int flags = ::fcntl(fd, F_GETFL, 0);
  return flags >= 0 && ::fcntl(fd, F_SETFL, flags | O_NONBLOCK) == 0;
}

}  // namespace comanip::host_can
