#pragma once
// A CAN bus as the host sees it: the one interface the comanip-can tool and the simulated board's
// bus endpoints are written against. Backends (chosen at run time by the tool's options):
//   - SocketCAN (`--iface can0`): a raw CAN socket on a Linux interface (socketcan_transport.hpp);
//     its frame handling also runs on any file descriptor carrying `struct can_frame`, e.g. one end
//     of socketpair(AF_UNIX, SOCK_SEQPACKET), so it is tested where the kernel has no AF_CAN;
//   - socketcand over TCP (`--socketcand HOST:PORT`): the socketcand daemon's text protocol in raw
//     mode (socketcand_transport.hpp), which the simulated board also serves on loopback.
// Host side only (heap, exceptions and virtual calls are fine here; never on the board).
#include <cstdint>
#include <memory>
#include <string>

#include "firmware/can/can_frame.hpp"

namespace comanip::host_can {

enum class TransportStatus {
  kOk = 0,
  kTimeout,  // nothing within the time asked (receive only)
  kClosed,   // the other end went away (socketcand server or client closed, interface down)
  kError,    // anything else; last_error() says what
};

struct StampedFrame {
  can::CanFrame frame{};
  // Receive time in seconds: the kernel's timestamp (SocketCAN) or the one socketcand sends,
  // else the host's CLOCK_REALTIME at reception. Used for gap detection in telemetry records.
  double time_s = 0.0;
};

class CanTransport {
 public:
  virtual ~CanTransport() = default;
  // Queues one frame for the bus. kOk once handed to the kernel / written to the socket.
  virtual TransportStatus send(const can::CanFrame& frame) = 0;
  // Waits at most timeout_ms (0: do not wait) for one frame from the bus.
  virtual TransportStatus receive(StampedFrame& out, int timeout_ms) = 0;
  // What went wrong in the last call that did not return kOk/kTimeout.
  virtual const std::string& last_error() const = 0;
  // "socketcan can0", "socketcand 127.0.0.1:29536 bus vcan0": for messages.
  virtual std::string describe() const = 0;
  // Frames from the bus that receive() skipped because the comanip protocol has none like them
  // (extended ids, remote, error or CAN FD frames, malformed input). Non-zero means another kind
  // of node or a misconfigured bridge on the bus. Not pure: a backend that cannot tell says 0.
  virtual std::uint64_t skipped_frames() const { return 0; }
};

// Why a transport could not be opened: each has its own message and exit code in comanip-can.
enum class OpenError {
  kNone = 0,
  kNoSuchInterface,   // SocketCAN: no interface of that name (ENODEV)
  kNoCanSupport,      // SocketCAN: the kernel has no AF_CAN (EAFNOSUPPORT / EPROTONOSUPPORT)
  kConnectFailed,     // socketcand: the TCP connection was refused or timed out
  kProtocol,          // socketcand: no `< hi >`, the bus was refused, or rawmode was refused
  kBadAddress,        // an address that does not parse (HOST:PORT)
};

struct OpenResult {
  std::unique_ptr<CanTransport> transport;  // null unless error == kNone
  OpenError error = OpenError::kNone;
  std::string message;                      // for the user: what, and what to try
};

}  // namespace comanip::host_can
