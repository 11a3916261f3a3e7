#pragma once
// The configuration blob transfer (docs/can-protocol.md, "Configuration load"): ConfigControl
// begin with the length and CRC-32, ConfigData chunks of 6 bytes with at most 4 unacknowledged,
// a resend from the chunk the board names when it answers `sequence` (or from the oldest
// unacknowledged one after a timeout), then commit. The blob's layout is not defined yet (the
// protocol leaves it for later): this sends any file as opaque bytes.
#include <cstdint>
#include <vector>

#include "host_tools/can/tool/board_client.hpp"

namespace comanip::can_tool {

inline constexpr int kConfigWindow = 4;  // chunks the host may have unacknowledged

struct TransferReport {
  std::size_t chunks = 0;
  std::size_t sent = 0;     // ConfigData frames sent, resends included
  std::size_t rewinds = 0;  // `sequence` answers and timeouts that made the host resend
};

Status load_config(BoardClient& client, const std::vector<std::uint8_t>& blob, TransferReport* report = nullptr);

}  // namespace comanip::can_tool
