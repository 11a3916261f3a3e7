#pragma once
// One screen of `comanip-can monitor`: the board's heartbeat (state, faults), the latest
// telemetry sample per joint (τ_s, τ_e, τ_d, ε_τ, q, q̇), β, loop timing and the lost-sample
// count, as plain text. On a terminal the monitor runs in the alternate screen (what the user's
// terminal held comes back untouched when it ends) and redraws each view in place: cursor home,
// every line cleared to its end as it is written, then the rest of the screen cleared, never the
// whole screen (no flicker). To a file or a pipe the views follow one another as plain text, no
// escape sequence. Pure functions, so they are testable.
#include <cstdint>
#include <optional>
#include <string>

#include "firmware/can/can_messages.hpp"
#include "host_tools/can/tool/telemetry_assembler.hpp"

namespace comanip::can_tool {

struct MonitorState {
  std::string where;  // "node 1 on socketcan can0"
  std::optional<can::Heartbeat> heartbeat;
  bool board_present = false;
  float rate_Hz = 0.0f;
  std::string rate_note;  // after the rate: "(was off: on for this monitor, ...)"
  double elapsed_s = 0.0;
  std::optional<TelemetrySample> latest;
  std::uint64_t complete = 0, lost = 0;
  std::uint32_t overruns = 0;   // summed over the samples shown so far
  float step_max_us = 0.0f;     // longest over the samples so far
};

// One view; `ansi`: to redraw in place on a terminal.
std::string render_monitor(const MonitorState& m, bool ansi);
// Around the views on a terminal: into the alternate screen, cleared once, the cursor hidden; and
// back out (cursor shown, the user's screen restored).
std::string monitor_screen_begin();
std::string monitor_screen_end();

}  // namespace comanip::can_tool
