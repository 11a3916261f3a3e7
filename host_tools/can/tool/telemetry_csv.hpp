#pragma once
// The record command's CSV: one row per complete telemetry sample, units in the column names
// (joints numbered 1-4 as in the simulator's signals.csv; joints 1-3 revolute: N.m, rad; joint 4
// the insertion: N, m), and `lost_before`, the samples lost just before the row, so that a gap is
// visible in the file and not only in the summary. The last two columns, `state` and `faults`,
// are the board's state (can::BoardState's number) and latched fault word as its latest heartbeat
// gave them (a heartbeat every 100 ms: they may lag the sample by that much).
#include <cstdint>
#include <string>
#include <vector>

#include "host_tools/can/tool/telemetry_assembler.hpp"

namespace comanip::can_tool {

std::vector<std::string> telemetry_csv_columns();
std::string telemetry_csv_header();
// What the latest heartbeat said (the rows' state and faults).
struct HeartbeatColumns {
  int state = -1;           // can::BoardState; −1: no heartbeat yet
  std::uint32_t faults = 0;
};
// t0_s: the first sample's receive time (t_s starts at 0).
std::string telemetry_csv_row(const TelemetrySample& s, double t0_s, const HeartbeatColumns& hb = {});
// "tau_s1_Nm", "q4_m": the column of a per-joint signal; `joint` is the array index 0-3 (of
// TelemetrySample, of the wire's joint field), the name carries the joint's number 1-4.
std::string joint_column(const std::string& signal, int joint);

}  // namespace comanip::can_tool
