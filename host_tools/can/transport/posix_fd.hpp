#pragma once
// The few POSIX pieces both transports and the socketcand server share: owning a descriptor,
// waiting on one against a deadline (poll, restarted on EINTR with the time left), the clocks, and
// errno as text. Internal to the transports; not part of the CanTransport interface.
#include <cstdint>
#include <string>

namespace comanip::host_can {

// Owns a file descriptor; closes it once.
class UniqueFd {
 public:
  UniqueFd() = default;
  explicit UniqueFd(int fd) : fd_(fd) {}
  UniqueFd(const UniqueFd&) = delete;
  UniqueFd& operator=(const UniqueFd&) = delete;
  UniqueFd(UniqueFd&& o) noexcept : fd_(o.release()) {}
  UniqueFd& operator=(UniqueFd&& o) noexcept;
  ~UniqueFd() { reset(); }

  int get() const { return fd_; }
  bool valid() const { return fd_ >= 0; }
  int release() {
    const int fd = fd_;
    fd_ = -1;
    return fd;
  }
  void reset(int fd = -1);

 private:
  int fd_ = -1;
};

// Milliseconds on CLOCK_MONOTONIC: for deadlines (never jumps).
std::int64_t monotonic_ms();
// Seconds on CLOCK_REALTIME: what a frame is stamped with when the kernel gives no timestamp.
double realtime_s();

enum class WaitResult { kReady, kTimeout, kError };
// Waits until `fd` reports one of `events` (POLLIN, POLLOUT), or an error/hang-up, or until
// `deadline_ms` (monotonic_ms() time; a deadline already passed polls once without waiting).
// kError leaves errno set. `revents`, if given, receives what poll reported.
WaitResult wait_until(int fd, short events, std::int64_t deadline_ms, short* revents = nullptr);

// Deadline for a timeout in milliseconds from now (negative timeouts count as 0).
inline std::int64_t deadline_after(int timeout_ms) { return monotonic_ms() + (timeout_ms > 0 ? timeout_ms : 0); }

// strerror(err) with the symbolic name where it helps ("Connection refused (ECONNREFUSED)").
std::string errno_text(int err);

// O_NONBLOCK on; false (errno set) if fcntl fails.
bool set_nonblocking(int fd);

}  // namespace comanip::host_can
