#include "host_tools/can/tool/monitor_view.hpp"

#include <fmt/format.h>

#include "host_tools/can/tool/frame_text.hpp"

namespace comanip::can_tool {

std::string render_monitor(const MonitorState& m, bool ansi) {
  std::string s = ansi ? "\x1b[H\x1b[2J" : "";
  s += fmt::format("comanip-can monitor: {}   {:.1f} s   (Ctrl-C quits)\n", m.where, m.elapsed_s);
  if (m.heartbeat) {
    s += fmt::format("board: {}{}   faults: {}   uptime {:.1f} s\n",
                     can::kBoardStateNames[static_cast<std::size_t>(m.heartbeat->state)],
                     m.board_present ? "" : " (LOST: no heartbeat for 350 ms)", fault_names(m.heartbeat->faults),
                     m.heartbeat->uptime_ms / 1000.0);
  } else {
    s += "board: no heartbeat yet\n";
  }
  s += fmt::format("telemetry: {} Hz{}{}   samples {}   lost {}   overruns {}   longest step {:.2f} us\n", m.rate_Hz,
                   m.rate_note.empty() ? "" : " ", m.rate_note, m.complete, m.lost, m.overruns, m.step_max_us);
  if (!m.latest) {
    s += "no telemetry sample yet\n";
    return s;
  }
  const TelemetrySample& t = *m.latest;
  s += fmt::format("seq {:3}   beta {:.5f}   step {:.2f} us   law status: {}\n\n", t.seq, t.status.beta,
                   t.status.step_time_us, law_status_names(t.status.law_status));
  s += fmt::format("{:<6}{:>11}{:>11}{:>11}{:>11}{:>13}{:>11}{:>7}\n", "joint", "tau_s", "tau_e", "tau_d", "eps", "q",
                   "qd", "duty");
  for (int j = 0; j < kJoints; ++j) {
    const auto i = static_cast<std::size_t>(j);
    const bool lin = j == kJoints - 1;
    s += fmt::format("{:<6}{:>11.3f}{:>11.3f}{:>11.3f}{:>11.3f}{:>13.6f}{:>11.3f}{:>7.2f}   {}\n", j + 1,
                     t.torques[i].tau_s, t.torques[i].tau_e, t.torques[i].tau_d, t.motion[i].eps, t.motion[i].q,
                     t.motion[i].qd, t.torques[i].duty, lin ? "N, m, m/s" : "N.m, rad, rad/s");
  }
  return s;
}

}  // namespace comanip::can_tool
