#pragma once
// The SocketCAN backend: a raw CAN socket (PF_CAN, SOCK_RAW, CAN_RAW) on a Linux interface.
//
// The frame handling is separate from opening: SocketCanTransport runs on any socket whose records
// are one `struct can_frame` each (linux/can.h, 16 bytes), a bound CAN_RAW socket or one end of
// socketpair(AF_UNIX, SOCK_SEQPACKET). That is how it is tested on kernels without AF_CAN (this
// one, and CI: docs/can-transports.md).
//
// What reaches the caller is exactly the comanip bus's frames: 11-bit data frames of 0..8 bytes.
// Extended, remote and error frames, CAN FD frames and records of the wrong size are skipped and
// counted (counters()); send() refuses an identifier over 0x7FF or a length over 8.
#include <cstdint>
#include <string>

#include "host_tools/can/transport/can_transport.hpp"
#include "host_tools/can/transport/posix_fd.hpp"

namespace comanip::host_can {

// Opens `iface` (e.g. "can0"): socket, SIOCGIFINDEX, interface up, own frames not received back,
// kernel receive timestamps (SO_TIMESTAMP), bind. Errors: kNoCanSupport (the kernel has no AF_CAN,
// as here: use --socketcand), kNoSuchInterface (no such interface, not a CAN interface, or down),
// each message with the commands to try.
OpenResult open_socketcan(const std::string& iface);

class SocketCanTransport final : public CanTransport {
 public:
  struct Counters {
    std::uint64_t received = 0;      // frames handed to the caller
    std::uint64_t sent = 0;
    std::uint64_t extended = 0;      // CAN_EFF_FLAG
    std::uint64_t remote = 0;        // CAN_RTR_FLAG
    std::uint64_t error_frames = 0;  // CAN_ERR_FLAG (only if an error filter was set on the socket)
    std::uint64_t too_long = 0;      // len > 8
    std::uint64_t wrong_size = 0;    // a record that is not 16 bytes (a CAN FD frame: 72)
  };

  // Takes ownership of `fd` (closed by the destructor) and makes it non-blocking; asks for
  // SO_TIMESTAMP (frames are stamped with CLOCK_REALTIME at reception where the socket gives none).
  // `description` is what describe() returns ("socketcan can0").
  SocketCanTransport(UniqueFd fd, std::string description);

  TransportStatus send(const can::CanFrame& frame) override;
  TransportStatus receive(StampedFrame& out, int timeout_ms) override;
  const std::string& last_error() const override { return last_error_; }
  std::string describe() const override { return description_; }
  std::uint64_t skipped_frames() const override;

  const Counters& counters() const { return counters_; }
  // How long send() retries while the interface's transmit queue is full (ENOBUFS / EAGAIN)
  // before it reports the bus congested. A burst of the protocol's configuration chunks fills a
  // CAN controller's queue for a few milliseconds; longer means no node is acknowledging.
  void set_send_retry_ms(int ms) { send_retry_ms_ = ms; }
  int fd() const { return fd_.get(); }

 private:
  TransportStatus fail(TransportStatus status, std::string message);

  UniqueFd fd_;
  std::string description_;
  std::string last_error_;
  Counters counters_;
  int send_retry_ms_ = 50;
};

}  // namespace comanip::host_can
