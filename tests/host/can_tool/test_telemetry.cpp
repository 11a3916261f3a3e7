// Lost telemetry samples (docs/can-protocol.md, "Telemetry"): (seq − previous − 1) mod 256,
// round(Δt · rate) − 1 when Δt > 128/rate, a sample with a frame missing counted lost. Frames
// are built by hand: id 0x060 + slot (slot 0 status, 1 + 2j torques j, 2 + 2j motion j), 8
// bytes, the sequence number in byte 0.
#include <gtest/gtest.h>

#include <vector>

#include "host_tools/can/tool/monitor_view.hpp"
#include "host_tools/can/tool/telemetry_assembler.hpp"
#include "host_tools/can/tool/telemetry_csv.hpp"

namespace comanip::can_tool {
namespace {

struct Feed {
  explicit Feed(float rate) : a(rate, [this](const TelemetrySample& s) { samples.push_back(s); }) {}
  // One burst of node 1 at time t, without the frame `skip` (−1: all 9).
  void burst(int seq, double t, int skip = -1) {
    for (int slot = 0; slot < 9; ++slot) {
      if (slot == skip) continue;
      can::CanFrame f{};
      f.id = static_cast<std::uint16_t>(0x060 + slot);
      f.len = 8;
      f.data[0] = static_cast<std::uint8_t>(seq);
      a.on_frame(f, t + 1e-5 * slot);
    }
  }
  std::vector<TelemetrySample> samples;
  TelemetryAssembler a;
};

TEST(CanToolTelemetry, TheSequenceWrapsAt255WithoutLoss) {
  Feed f(100.0f);
  f.burst(254, 0.00);
  f.burst(255, 0.01);
  f.burst(0, 0.02);
  f.burst(1, 0.03);
  EXPECT_EQ(f.a.complete(), 4u);
  EXPECT_EQ(f.a.lost(), 0u);
  ASSERT_EQ(f.samples.size(), 4u);
  EXPECT_EQ(f.samples[2].seq, 0);
}

TEST(CanToolTelemetry, GapsInTheCounter) {
  Feed f(100.0f);
  f.burst(10, 0.00);
  f.burst(13, 0.03);  // 11, 12 lost: 13 − 10 − 1 = 2
  EXPECT_EQ(f.a.lost(), 2u);
  EXPECT_EQ(f.samples.back().lost_before, 2u);
  // Across the wrap: 250 → 3 is (3 − 250 − 1) mod 256 = −248 + 256 = 8 lost.
  f.burst(250, 2.40);  // 13 → 250 is 236 lost, Δt = 2.37 s > 1.28 s: by time, round(237) − 1 = 236
  EXPECT_EQ(f.a.lost(), 2u + 236u);
  f.burst(3, 2.49);
  EXPECT_EQ(f.a.lost(), 2u + 236u + 8u);
  EXPECT_EQ(f.a.gap_lost(), f.a.lost());
  EXPECT_EQ(f.a.incomplete(), 0u);
}

// Receive times 1.7e9 s apart (an epoch clock against one started at 0) at 50 Hz: by time,
// round(1.7e9 · 50) − 1 = 84 999 999 999 samples lost, past 32 bits. The 64-bit count keeps it;
// the sample's lost_before (32 bits) saturates; nothing is converted out of range (undefined).
TEST(CanToolTelemetry, AGapPastThirtyTwoBitsIsCountedNotConvertedOutOfRange) {
  Feed f(50.0f);
  f.burst(0, 0.0);
  f.burst(1, 1.7e9);
  EXPECT_EQ(f.a.gap_lost(), 84'999'999'999u);
  ASSERT_EQ(f.samples.size(), 2u);
  EXPECT_EQ(f.samples[1].lost_before, 0xFFFFFFFFu);
  // A receive time going back (a clock reset) loses nothing by time: the counter says 0.
  f.burst(2, 5.0);
  EXPECT_EQ(f.a.gap_lost(), 84'999'999'999u);
  EXPECT_EQ(f.samples.back().lost_before, 0u);
}

TEST(CanToolTelemetry, ASampleWithAFrameMissingIsLost) {
  Feed f(400.0f);
  f.burst(0, 0.0000);
  f.burst(1, 0.0025, 4);  // slot 4 = 2 + 2 × 1, TelemetryMotion of joint 2 (wire index 1), missing
  f.burst(2, 0.0050);
  EXPECT_EQ(f.a.complete(), 2u);
  EXPECT_EQ(f.a.lost(), 1u);
  EXPECT_EQ(f.a.incomplete(), 1u);
  EXPECT_EQ(f.a.gap_lost(), 0u);
  ASSERT_EQ(f.samples.size(), 2u);
  EXPECT_EQ(f.samples[1].seq, 2);
  EXPECT_EQ(f.samples[1].lost_before, 1u);
  // The status frame missing: the same.
  f.burst(3, 0.0075, 0);
  f.burst(4, 0.0100);
  EXPECT_EQ(f.a.lost(), 2u);
  // The last sample incomplete at the end of the recording: lost too.
  f.burst(5, 0.0125, 8);
  f.a.finish();
  EXPECT_EQ(f.a.lost(), 3u);
  EXPECT_EQ(f.a.complete(), 3u);
}

TEST(CanToolTelemetry, LongGapsAreCountedByTime) {
  // At 400 Hz, 128/rate = 0.32 s. 300 samples lost: the next sample comes 301 periods later,
  // Δt = 301 / 400 = 0.7525 s, with seq (0 + 301) mod 256 = 45 (the counter alone says 44).
  Feed f(400.0f);
  f.burst(0, 0.0);
  f.burst(45, 0.7525);
  EXPECT_EQ(f.a.lost(), 300u);
  // Just at 128/rate the counter still decides: 100 lost over Δt = 0.32 s is counted 100, not by
  // time (Δt is not more than 128/rate).
  Feed g(400.0f);
  g.burst(0, 0.0);
  g.burst(101, 0.32 - 1e-5);
  EXPECT_EQ(g.a.lost(), 100u);
  // Rate unknown: the counter only.
  Feed h(0.0f);
  h.burst(0, 0.0);
  h.burst(45, 0.7525);
  EXPECT_EQ(h.a.lost(), 44u);
}

TEST(CanToolTelemetry, TheBurstInProgressAtTheEndMayComplete) {
  Feed f(100.0f);
  f.burst(0, 0.0);
  f.a.stop_new_samples();
  f.burst(1, 0.01);  // started after the end: not a sample, not a loss
  f.a.finish();
  EXPECT_EQ(f.a.complete(), 1u);
  EXPECT_EQ(f.a.lost(), 0u);
}

TEST(CanToolTelemetry, CsvColumnsCarryUnits) {
  const auto c = telemetry_csv_columns();
  ASSERT_EQ(c.size(), 7u + 7u * 4u + 2u);
  EXPECT_EQ(c[35], "state");   // the latest heartbeat's
  EXPECT_EQ(c[36], "faults");
  // Joints numbered 1-4 (yaw, pitch, roll, insertion), as in the simulator's signals.csv.
  EXPECT_EQ(c[7], "tau_s1_Nm");
  EXPECT_EQ(c[10], "eps1_Nm");
  EXPECT_EQ(c[11], "duty1");
  EXPECT_EQ(c[12], "q1_rad");
  EXPECT_EQ(c[13], "qd1_rad_s");
  EXPECT_EQ(c[7 + 21], "tau_s4_N");
  EXPECT_EQ(c[7 + 21 + 5], "q4_m");
  EXPECT_EQ(c[7 + 21 + 6], "qd4_m_s");
}

// On a terminal a view is redrawn in place (ECMA-48): ESC [ H (cursor home) first, ESC [ K (erase
// to the end of the line) before every newline, ESC [ J (erase below) last, and never ESC [ 2 J
// (erase the whole screen, which flickers and wiped what else the terminal showed). The text
// between is the plain view, which is what a file or a pipe gets, with no escape at all.
TEST(CanToolTelemetry, MonitorRedrawsInPlaceOnATerminal) {
  MonitorState m;
  m.where = "node 1 on fake bus";
  m.rate_Hz = 50.0f;
  m.latest = TelemetrySample{};
  const std::string plain = render_monitor(m, false);
  const std::string tty = render_monitor(m, true);
  EXPECT_EQ(plain.find('\x1b'), std::string::npos) << plain;
  ASSERT_EQ(tty.rfind("\x1b[H", 0), 0u);
  EXPECT_EQ(tty.find("\x1b[2J"), std::string::npos);
  ASSERT_GE(tty.size(), 3u);
  EXPECT_EQ(tty.substr(tty.size() - 3), "\x1b[J");
  std::string stripped = tty.substr(3, tty.size() - 6);
  std::size_t lines = 0;
  for (std::size_t at = stripped.find('\n'); at != std::string::npos; at = stripped.find('\n', at + 1)) {
    ASSERT_GE(at, 3u);
    EXPECT_EQ(stripped.substr(at - 3, 3), "\x1b[K") << "line " << lines;
    ++lines;
  }
  for (std::size_t at; (at = stripped.find("\x1b[K")) != std::string::npos;) stripped.erase(at, 3);
  EXPECT_EQ(stripped, plain);
  EXPECT_GE(lines, 9u);  // 4 lines of state, a blank, the header, 4 joints
  // The alternate screen around the views, the cursor hidden while in it.
  EXPECT_EQ(monitor_screen_begin(), "\x1b[?1049h\x1b[?25l\x1b[H\x1b[2J");
  EXPECT_EQ(monitor_screen_end(), "\x1b[?25h\x1b[?1049l");
}

TEST(CanToolTelemetry, MonitorScreenShowsLossesAndJoints) {
  MonitorState m;
  m.where = "node 1 on fake bus";
  m.rate_Hz = 100.0f;
  m.complete = 10;
  m.lost = 2;
  TelemetrySample s{};
  s.torques[3].tau_s = 1.5f;
  m.latest = s;
  const std::string screen = render_monitor(m, false);
  EXPECT_NE(screen.find("lost 2"), std::string::npos) << screen;
  EXPECT_NE(screen.find("1.500"), std::string::npos) << screen;
  EXPECT_NE(screen.find("N, m, m/s"), std::string::npos) << screen;
  // The insertion (index 3) is joint 4 on the screen, as in the CSV and the simulator: its row
  // starts with "4" and carries the 1.5 N.
  const auto row = screen.find("\n4 ");
  ASSERT_NE(row, std::string::npos) << screen;
  EXPECT_NE(screen.substr(row, screen.find('\n', row + 1) - row).find("1.500"), std::string::npos) << screen;
  EXPECT_NE(screen.find("\n1 "), std::string::npos) << screen;
  EXPECT_EQ(screen.find("\n0 "), std::string::npos) << screen;
}

}  // namespace
}  // namespace comanip::can_tool
