#include "host_tools/can/tool/monitor_view.hpp"

#include <fmt/format.h>

#include "host_tools/can/tool/frame_text.hpp"

namespace comanip::can_tool {

namespace {
// ECMA-48 / xterm sequences: CUP home, EL 0 (erase to the end of the line), ED 0 (erase below),
// DECSET 1049 (the alternate screen, saving the cursor), DECTCEM 25 (cursor visible).
constexpr const char* kHome = "\x1b[H";
constexpr const char* kEraseLineEnd = "\x1b[K";
constexpr const char* kEraseBelow = "\x1b[J";

// The view in place: from the top left, each line written over the previous view's and cleared to
// its end, the previous view's extra lines cleared below.
std::string in_place(const std::string& view) {
  std::string s = kHome;
  for (const char c : view) {
    if (c == '\n') s += kEraseLineEnd;
    s += c;
  }
  return s + kEraseBelow;
}

std::string plain_view(const MonitorState& m);
}  // namespace

std::string monitor_screen_begin() { return "\x1b[?1049h\x1b[?25l\x1b[H\x1b[2J"; }
std::string monitor_screen_end() { return "\x1b[?25h\x1b[?1049l"; }

std::string render_monitor(const MonitorState& m, bool ansi) {
  const std::string view = plain_view(m);
  return ansi ? in_place(view) : view;
}

namespace {
std::string plain_view(const MonitorState& m) {
  std::string s;
  s += fmt::format("comanip-can monitor: {}   {:.1f} s   (Ctrl-C quits)\n", m.where, m.elapsed_s);
  if (m.heartbeat) {
    s += fmt::format("board: {}{}   faults: {}   uptime {:.1f} s\n",
                     can::kBoardStateNames[static_cast<std::size_t>(m.heartbeat->state)],
                     m.board_present ? "" : " (LOST: no heartbeat for 350 ms)", fault_names(m.heartbeat->faults),
                     m.heartbeat->uptime_10ms / 100.0);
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
}  // namespace

}  // namespace comanip::can_tool
