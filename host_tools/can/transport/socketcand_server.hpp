#pragma once
// The simulated board's bus as a socketcand server on TCP (docs/can-transports.md: this kernel has no
// AF_CAN, so the simulated bus is reached the way a remote SocketCAN bus is, through the
// socketcand protocol in raw mode; docs/can-transports.md). comanip-can connects with
// `--socketcand 127.0.0.1:PORT`, python-can with interface="socketcand".
//
// Single-threaded and non-blocking: the simulator's loop calls poll() and broadcast() and nothing
// here ever waits longer than poll's timeout. Per client: `< hi >` on connect, `< open BUS >`
// (only the bus this server was made with; any other gets `< error … >` and the connection is
// closed), `< rawmode >`, then `< send … >` frames in and `< frame … >` frames out. As on a real
// bus, a frame one client sends reaches every other client in raw mode, not its sender.
//
// Output is bounded per client: a frame that does not fit in a client's buffer is dropped for that
// client and counted (client_stats()), so a slow or stuck client costs frames, never the
// simulator's time or memory.
//
// python-can 4.1 (Debian's python3-can) compatibility: its client compares each handshake reply
// with one recv(), so `< hi >` and each `< ok >` go out as exactly one write with no newline and
// nothing after them until the client has had time to read (frames are held for rawmode_hold_ms
// after the rawmode `< ok >`). It also loses one character after the last complete message of each
// 1 KiB read, so every `< frame … >` goes out preceded by one space: the lost character is that
// space, never a frame's '<' (socketcand clients skip anything outside '<' … '>').
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "firmware/can/can_frame.hpp"

namespace comanip::sim {

struct SocketcandServerOptions {
  std::string host = "127.0.0.1";  // the address to listen on (numeric, or a name that resolves)
  std::uint16_t port = 0;          // 0: any free port, see port()
  std::string bus = "can0";        // the one bus name clients may open
  std::size_t max_output_bytes = 64 * 1024;  // per client, about 2,000 frames
  int rawmode_hold_ms = 100;       // frames to a client wait this long after its rawmode `< ok >`
  std::size_t max_clients = 16;
};

struct SocketcandClientStats {
  std::string peer;              // "127.0.0.1:51234"
  bool raw = false;              // in raw mode: receives the bus's frames
  std::uint64_t frames_in = 0;   // `< send … >` taken from it
  std::uint64_t frames_out = 0;  // `< frame … >` queued for it
  std::uint64_t dropped = 0;     // frames it missed: its output buffer was full
  std::uint64_t refused = 0;     // its messages refused with `< error … >` (malformed, extended id, unsupported)
  std::size_t queued_bytes = 0;  // written to its buffer, not yet taken by its socket (≤ max_output_bytes
                                 // for frames; replies to its commands may add up to 4 KiB more)
};

class SocketcandServer {
 public:
  // Listens at once. Throws std::runtime_error naming the address and the reason (port in use…).
  explicit SocketcandServer(SocketcandServerOptions options = {});
  ~SocketcandServer();
  SocketcandServer(const SocketcandServer&) = delete;
  SocketcandServer& operator=(const SocketcandServer&) = delete;

  std::uint16_t port() const { return port_; }
  std::string address() const;  // "127.0.0.1:41234", what a client passes to --socketcand
  const std::string& bus() const { return options_.bus; }

  // Waits at most timeout_ms (0: not at all) for activity, then accepts new clients, runs their
  // handshakes, reads their messages, writes what is queued for them, drops the ones that left.
  // Frames the clients sent are appended to `from_clients`, in order of arrival.
  void poll(int timeout_ms, std::vector<can::CanFrame>& from_clients);
  // A frame on the bus (from the simulated board) at time_s, to every client in raw mode. Never
  // blocks. Frames relayed between clients carry the time of the last broadcast.
  void broadcast(const can::CanFrame& frame, double time_s);

  std::size_t clients() const;  // connected, in any state
  std::vector<SocketcandClientStats> client_stats() const;
  std::uint64_t dropped_total() const;  // every client's dropped frames, gone ones included

 private:
  struct Client;
  void accept_clients();
  void read_client(Client& c, std::vector<can::CanFrame>& from_clients);
  void handle(Client& c, std::vector<can::CanFrame>& from_clients);
  void relay(const Client& from, const can::CanFrame& frame);
  bool queue(Client& c, const std::string& message, bool droppable);
  void flush(Client& c);
  void refuse(Client& c, const std::string& why, bool close);
  void reap();

  SocketcandServerOptions options_;
  int listen_fd_ = -1;
  std::uint16_t port_ = 0;
  std::vector<std::unique_ptr<Client>> clients_;
  double last_time_s_ = 0.0;
  std::uint64_t dropped_gone_ = 0;
};

}  // namespace comanip::sim
