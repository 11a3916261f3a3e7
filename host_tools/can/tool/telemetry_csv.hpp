#pragma once
// The record command's CSV: one row per complete telemetry sample, units in the column names
// (joints 0..2 revolute: N.m, rad; joint 3 the insertion: N, m), and `lost_before`, the samples
// lost just before the row, so that a gap is visible in the file and not only in the summary.
#include <string>
#include <vector>

#include "host_tools/can/tool/telemetry_assembler.hpp"

namespace comanip::can_tool {

std::vector<std::string> telemetry_csv_columns();
std::string telemetry_csv_header();
// t0_s: the first sample's receive time (t_s starts at 0).
std::string telemetry_csv_row(const TelemetrySample& s, double t0_s);
// "tau_s0_Nm", "q3_m": the column of a per-joint signal.
std::string joint_column(const std::string& signal, int joint);

}  // namespace comanip::can_tool
