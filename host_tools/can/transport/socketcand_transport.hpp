#pragma once
// The socketcand backend: a CAN bus reached over TCP through a socketcand server in raw mode
// (linux-can/socketcand; comanip-sim's simulated bus serves the same protocol on loopback, which is
// how the tool reaches a bus on kernels without AF_CAN, docs/can-transports.md).
//
// open_socketcand connects (non-blocking connect bounded by the timeout), waits for `< hi >`,
// opens the bus (`< open BUS >` → `< ok >`) and switches to raw mode (`< rawmode >` → `< ok >`),
// all within `timeout_ms`. Then frames go out as `< send … >` and come in as `< frame … >`.
#include <cstdint>
#include <string>

#include "host_tools/can/transport/can_transport.hpp"
#include "host_tools/can/transport/posix_fd.hpp"
#include "host_tools/can/transport/socketcand_protocol.hpp"

namespace comanip::host_can {

// socketcand's port when it is not told otherwise.
inline constexpr std::uint16_t kSocketcandDefaultPort = 29536;

// `host_port` is HOST:PORT ("127.0.0.1:29536", "localhost:29536", "[::1]:29536"). Errors:
// kBadAddress (does not parse or resolve; a bad bus name), kConnectFailed (refused, unreachable,
// no answer within the timeout: with the errno text and the address), kProtocol (no `< hi >`, the
// bus refused, rawmode refused: what was expected and what came).
OpenResult open_socketcand(const std::string& host_port, const std::string& bus = "can0", int timeout_ms = 2000);

// "HOST:PORT" → host and port (1..65535); brackets around an IPv6 host are removed. On failure,
// false and `why` says what is wrong.
bool parse_host_port(const std::string& host_port, std::string& host, std::uint16_t& port, std::string& why);

class SocketcandTransport final : public CanTransport {
 public:
  struct Counters {
    std::uint64_t received = 0;       // frames handed to the caller
    std::uint64_t sent = 0;
    std::uint64_t extended = 0;       // `< frame >` with an extended id: not ours, skipped
    std::uint64_t other_frames = 0;   // `< rtr … >`, `< fdframe … >`: skipped
    std::uint64_t malformed = 0;      // messages that do not parse (parse_message's kMalformed)
    std::uint64_t server_errors = 0;  // `< error … >` (a refused command, or a bus error frame)
    std::uint64_t unexpected = 0;     // any other message in raw mode (an `< ok >`, an `< echo >`)
    std::string last_server_error;    // the text of the last `< error … >`
  };

  // Over a connected TCP socket on which the handshake is done. `parser` carries whatever came
  // after the handshake's last `< ok >` (frames may follow it in the same read). send() waits at
  // most `send_timeout_ms` for room in the socket.
  SocketcandTransport(UniqueFd fd, std::string description, socketcand::StreamParser parser, int send_timeout_ms);

  TransportStatus send(const can::CanFrame& frame) override;
  TransportStatus receive(StampedFrame& out, int timeout_ms) override;
  const std::string& last_error() const override { return last_error_; }
  std::string describe() const override { return description_; }
  std::uint64_t skipped_frames() const override;

  const Counters& counters() const { return counters_; }
  const socketcand::StreamParser& parser() const { return parser_; }

 private:
  TransportStatus fail(TransportStatus status, std::string message);

  UniqueFd fd_;
  std::string description_;
  socketcand::StreamParser parser_;
  int send_timeout_ms_;
  bool broken_ = false;  // a message was cut short on the wire: the stream is out of step
  std::string last_error_;
  Counters counters_;
};

}  // namespace comanip::host_can
