#pragma once
// The host's side of a conversation with one board over a CanTransport (docs/can-protocol.md):
// send a request, wait for the matching reply with a timeout, retry what the protocol lets a host
// retry. In the background of every wait it listens to the board's heartbeats (presence, loss
// after 350 ms, reboot from the uptime going back), sends HostHeartbeat every 100 ms (a board
// armed by this tool would otherwise trip host_silent), and hands telemetry frames to a sink.
//
// What is retried, and why it is safe:
//   - reads (ParamRead, VersionRequest): no effect on the board;
//   - Command and RampBeta: with the same token, which the board answers from its token memory
//     without acting twice;
//   - immediate ParamWrite: the same value again leaves the same value in force;
//   - a staged write is never resent alone (the board counts writes, so a resend after a lost
//     reply would be counted twice and the commit refused with `sequence`): a lost staged reply
//     restarts the whole set from Stage begin, which drops the staged writes;
//   - Stage commit: resent once; a `no_session` answer to the resend means the first one was
//     applied (the session closes on success), which the client then checks by reading back.
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "firmware/can/can_messages.hpp"
#include "host_tools/can/tool/board_presence.hpp"
#include "host_tools/can/tool/clock.hpp"
#include "host_tools/can/tool/param_names.hpp"
#include "host_tools/can/tool/status.hpp"
#include "host_tools/can/transport/can_transport.hpp"

namespace comanip::can_tool {

inline constexpr double kHostHeartbeatPeriod_s = 0.1;
inline constexpr double kNeverHeardWait_s = 0.35;  // VersionRequest, then this long: absent
inline constexpr double kCommitReply_s = 0.2;      // the board asks the passivity gate
inline constexpr double kSaveReply_s = 5.0;        // the flash write

struct ClientOptions {
  std::uint8_t node = 1;
  double reply_timeout_s = 0.1;  // an ordinary request: the board answers within 50 ms
  int retries = 2;               // extra attempts of a request the protocol lets a host retry
  std::optional<std::uint8_t> first_token;  // tests; else random (see next_token)
};

struct BoardIdentity {
  can::Version version{};
  can::BoardInfo info{};
};

class BoardClient {
 public:
  using Frame = host_can::StampedFrame;
  using Match = std::function<bool(const Frame&)>;

  BoardClient(host_can::CanTransport& transport, Clock& clock, ClientOptions options);

  // The "never heard from" rule, then the version check: VersionRequest to the node, 350 ms for a
  // heartbeat or a Version (else kAbsent), Version and BoardInfo (else kTimeout), then protocol
  // version, joint count, parameter count and table CRC against the tool's (else kMismatch).
  Status connect();
  const std::optional<BoardIdentity>& identity() const { return identity_; }
  const BoardPresence& presence() const { return presence_; }

  // Waits for a heartbeat received after this call (status needs a fresh one).
  Status wait_heartbeat(double timeout_s);

  // The value in force (or staged, or live: β as the step uses it while a ramp runs).
  Status read_param(const ParamEntry& p, float& value, can::ParamSource source = can::ParamSource::kInForce);
  // Immediate write; `in_force` is the value the board reports in force afterwards.
  Status write_param(const ParamEntry& p, float value, float& in_force);
  // Law gains only, applied whole or not at all (Stage begin, staged writes, commit with the count).
  Status staged_set(const std::vector<Assignment>& set);
  Status command(can::CommandCode code, can::BoardState* state_after = nullptr);
  Status ramp_beta(float target, std::uint16_t duration_ms, can::BoardState* state_after = nullptr);

  // ---- primitives, for the configuration transfer, monitor and record ----
  void set_telemetry_sink(std::function<void(const Frame&)> sink) { telemetry_sink_ = std::move(sink); }
  // Checked in every wait: Ctrl-C.
  void set_stop(std::function<bool()> stop) { stop_ = std::move(stop); }
  enum class Wait { kMatched, kTimeout, kTransportError, kStopped };
  // Serves the background duties until `match` accepts a frame from the node or timeout_s passes.
  Wait wait_for(const Match& match, double timeout_s, Frame* got = nullptr);
  // Sends, then waits; resends up to `retries` times on a timeout. `what` names it in messages.
  Status request(const can::CanFrame& frame, const Match& match, double timeout_s, int retries,
                 const std::string& what, Frame* reply);
  Status send(const can::CanFrame& frame);
  // Background duties only, for `seconds` (or until stopped).
  Status pump(double seconds);
  std::uint8_t next_token() { return token_++; }

  std::uint8_t node() const { return options_.node; }
  const ClientOptions& options() const { return options_; }
  Clock& clock() { return clock_; }
  host_can::CanTransport& transport() { return transport_; }
  // "node 1 on socketcan can0"
  std::string where() const;
  // The message and code for a wait that ended without a reply.
  Status no_reply(const std::string& what, double timeout_s, int attempts);

 private:
  void handle(const Frame& f);
  bool from_node(const can::CanFrame& f) const;
  Status check_identity();

  host_can::CanTransport& transport_;
  Clock& clock_;
  ClientOptions options_;
  BoardPresence presence_;
  std::optional<BoardIdentity> identity_;
  std::optional<can::Version> version_;  // latest received
  std::optional<can::BoardInfo> info_;
  std::function<void(const Frame&)> telemetry_sink_;
  std::function<bool()> stop_;
  double next_host_heartbeat_s_ = 0.0;
  std::uint8_t host_counter_ = 0;
  std::uint8_t token_ = 0;
  std::string send_error_;
};

// What to try when the board refuses with `r` ("" when there is nothing to add).
std::string refusal_hint(can::Reason r);
// "a fault is latched (fault_latched)"
std::string reason_text(can::Reason r);
// A not_passive refusal's gate_detail byte (can::GateDetail) in words: the port, the joint, the
// binding condition and what to change; "" for no detail.
std::string gate_detail_text(std::uint8_t byte);

}  // namespace comanip::can_tool
