#include "host_tools/can/tool/config_transfer.hpp"

#include <fmt/format.h>

#include "firmware/can/can_transfer.hpp"

namespace comanip::can_tool {

namespace {
std::optional<can::ConfigReply> config_reply(const can::CanFrame& f) {
  can::ConfigReply r{};
  if (can::decode(f, r) != can::DecodeStatus::kOk) return std::nullopt;
  return r;
}
}  // namespace

Status load_config(BoardClient& client, const std::vector<std::uint8_t>& blob, TransferReport* report) {
  TransferReport rep;
  if (blob.empty() || blob.size() > 0xFFFFu) {
    return Status::fail(ExitCode::kUsage,
                        fmt::format("a configuration blob is 1 to 65535 bytes (a u16 length); this one is {}", blob.size()));
  }
  const auto length = static_cast<std::uint16_t>(blob.size());
  const std::uint32_t crc = can::crc32(blob.data(), blob.size());
  const std::size_t count = can::config_chunk_count(blob.size());
  rep.chunks = count;
  const std::uint8_t node = client.node();
  const double timeout = client.options().reply_timeout_s;
  const unsigned reboots = client.presence().reboots();
  const auto reply_of = [](can::ConfigOp op) {
    return [op](const BoardClient::Frame& f) {
      const auto r = config_reply(f.frame);
      return r && r->op == op;
    };
  };
  const auto abort_transfer = [&] {
    (void)client.request(can::encode(node, can::ConfigControl{can::ConfigOp::kAbort, 0, 0, 0}),
                         reply_of(can::ConfigOp::kAbort), timeout, client.options().retries, "ConfigControl abort",
                         nullptr);
  };
  const auto refused = [&](const char* step, can::Reason r, const std::string& more) {
    std::string m = fmt::format("{}: configuration {} refused: {}{}", client.where(), step, reason_text(r), more);
    if (std::string(step) == "commit" && r == can::Reason::kNotPassive) {
      m += "; the gains in force are not passive with this configuration (its inertias and geometry change M(q) "
           "and the workspace the gate sweeps): check the arm's figures, or lower K_p or the cutoffs first";
    } else if (const std::string h = refusal_hint(r); !h.empty()) {
      m += "; " + h;
    }
    return Status{ExitCode::kRefused, m, r, can::kNoIndex};
  };

  BoardClient::Frame reply;
  // A resent begin restarts the transfer on the board: safe to retry.
  if (Status s = client.request(can::encode(node, can::ConfigControl{can::ConfigOp::kBegin, 0, length, crc}),
                                reply_of(can::ConfigOp::kBegin), timeout, client.options().retries,
                                "ConfigControl begin", &reply);
      !s.ok())
    return s;
  if (const auto r = *config_reply(reply.frame); r.result != can::Reason::kOk) {
    const std::string more = r.result == can::Reason::kOutOfRange
                                 ? fmt::format(" (the board expects the length its BoardInfo announces; this blob is "
                                               "{} bytes)",
                                               length)
                                 : std::string();
    return refused("begin", r.result, more);
  }

  // Go-back-N over chunks: `acked` is the board's next expected chunk, `next` the next to send.
  std::size_t acked = 0, next = 0;
  bool rewinding = false;  // after a resend, the replies to the old chunks still in flight are stale
  int timeouts = 0;
  while (acked < count) {
    while (next < count && next < acked + kConfigWindow) {
      const can::ConfigData d = can::config_chunk(blob.data(), blob.size(), static_cast<std::uint16_t>(next));
      if (Status s = client.send(can::encode(node, d)); !s.ok()) return s;
      ++next;
      ++rep.sent;
    }
    const BoardClient::Wait w = client.wait_for(reply_of(can::ConfigOp::kData), timeout, &reply);
    if (w == BoardClient::Wait::kStopped) {
      abort_transfer();
      return Status::fail(ExitCode::kInterrupted, "interrupted during the configuration transfer (aborted)");
    }
    if (w == BoardClient::Wait::kTransportError) {
      return Status::fail(ExitCode::kTransport, fmt::format("{} failed during the configuration transfer: {}",
                                                            client.transport().describe(),
                                                            client.transport().last_error()));
    }
    if (client.presence().reboots() != reboots) {
      return Status::fail(ExitCode::kBoardLost, fmt::format("{} rebooted during the configuration transfer: nothing "
                                                            "was applied; load again",
                                                            client.where()));
    }
    if (w == BoardClient::Wait::kTimeout) {
      if (++timeouts > client.options().retries) {
        abort_transfer();
        return client.no_reply(fmt::format("ConfigData chunk {}", acked), timeout, timeouts);
      }
      next = acked;  // resend every unacknowledged chunk
      rewinding = true;
      ++rep.rewinds;
      continue;
    }
    const auto r = *config_reply(reply.frame);
    if (r.result == can::Reason::kOk) {
      timeouts = 0;
      rewinding = false;
      if (r.next_chunk > acked) acked = r.next_chunk;
      if (acked > next) next = acked;
      continue;
    }
    if (r.result == can::Reason::kSequence) {
      if (r.next_chunk > count) {
        abort_transfer();
        return refused("data", r.result, fmt::format(" (the board expects chunk {} of {})", r.next_chunk, count));
      }
      // The board's next chunk only moves forward: ahead of `acked`, its acks were lost (after a
      // timeout the resent chunks are refused as already received); go on from there.
      if (r.next_chunk > acked) {
        timeouts = 0;
        rewinding = false;
        acked = r.next_chunk;
        if (acked > next) next = acked;
        continue;
      }
      if (rewinding) continue;  // a chunk sent before the rewind, refused as expected
      acked = r.next_chunk;
      next = acked;  // resend from the chunk the board expects
      rewinding = true;
      ++rep.rewinds;
      continue;
    }
    abort_transfer();
    return refused("data", r.result, fmt::format(" at chunk {}", r.next_chunk));
  }

  if (Status s = client.request(can::encode(node, can::ConfigControl{can::ConfigOp::kCommit, 0, length, crc}),
                                reply_of(can::ConfigOp::kCommit), kCommitReply_s + timeout, client.options().retries,
                                "ConfigControl commit", &reply);
      !s.ok()) {
    abort_transfer();
    return s;
  }
  if (report != nullptr) *report = rep;
  if (const auto r = *config_reply(reply.frame); r.result != can::Reason::kOk) {
    abort_transfer();
    const std::string more =
        r.result == can::Reason::kCrc ? fmt::format(" (sent CRC-32 {:08x}, the board computed {:08x})", crc, r.crc)
                                      : std::string();
    return refused("commit", r.result, more + "; the old configuration stays in force");
  }
  return Status::success();
}

}  // namespace comanip::can_tool
