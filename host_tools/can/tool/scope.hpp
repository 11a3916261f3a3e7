#pragma once
// `comanip-can scope`: a live scope of one board in a local web page (docs/can-tool.md, "Live
// scope"). The tool serves the page (scope/, compiled in) and Debian's dygraphs on 127.0.0.1,
// keeps the host heartbeat going as `monitor` does, turns telemetry on for the run (and puts the
// board's rate back at the end), and runs the page's controls (arm, disarm, clear, β set and
// ramp) through the very functions of the CLI commands (commands.hpp), on the one thread that
// owns the board client; the HTTP threads only read a snapshot and queue requests.
#include <functional>
#include <string>

#include "host_tools/can/tool/commands.hpp"
#include "host_tools/can/tool/scope_history.hpp"

namespace comanip::can_tool {

// Without --rate, on a board whose telemetry is off: 100 Hz, 20 rows per poll of the page (5 a
// second), 12.4 % of the 1 Mbit/s bus at worst (twice kMonitorRate_Hz's figure,
// docs/can-protocol.md "Bus load and the rates refused"); it divides the 10 kHz control rate.
inline constexpr float kScopeRate_Hz = 100.0f;
inline constexpr int kScopeDefaultPort = 8080;
inline constexpr const char* kDygraphsDir = "/usr/share/javascript/dygraphs";  // Debian's libjs-dygraphs

struct ScopeOptions {
  int port = kScopeDefaultPort;  // on 127.0.0.1; 0: any free port (the URL printed says which)
  float rate_Hz = 0.0f;          // > 0: telemetry_rate for the run; else the board's, or kScopeRate_Hz if off
  std::string dygraphs_dir = kDygraphsDir;
  std::string duration;          // "" : until Ctrl-C or SIGTERM
  int history = static_cast<int>(kScopeHistory);  // telemetry samples kept for the page
  std::function<bool()> stop;    // Ctrl-C, SIGTERM
};

int run_scope(const Connect& connect, const ScopeOptions& options, CommandIo io);

}  // namespace comanip::can_tool
