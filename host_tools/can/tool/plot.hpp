#pragma once
// `comanip-can plot FILE.csv`: a run's torques and torque error against time, as the paper's
// Figures 6 (τ_s, τ_e, τ_d of one joint, with β beneath) and 7 (ε_τ = τ_d − τ_e, one panel per
// joint in its unit), written as PNG by Debian's gnuplot (gnuplot-nox, pngcairo terminal) from a
// script kept beside them. It reads a recording (`comanip-can record`) or the simulator's
// signals.csv (the same column names), and can overlay a second run of either kind.
#include <string>
#include <vector>

#include "host_tools/can/tool/status.hpp"

namespace comanip::can_tool {

struct PlotFiles {
  std::string torques, error, script;
};

struct PlotOptions {
  std::string prefix;   // the output path without extension ("out/run1" → out/run1_torques.png ...)
  int joint = 0;        // 1..4; 0: the loaded joint (the largest RMS of τ_s, in its own unit)
  std::string overlay;  // a second run drawn over the first (its torques of the same joint), or ""
};

// A mark on the time axis: where β starts to change, the law's limits engage or release, the
// board's state or faults change (the columns that carry them: beta, law_status or status, state,
// faults).
struct PlotEvent {
  double t_s = 0.0;
  std::string what;
};

// What plot_record learnt from the file: the joint drawn and the events marked.
struct PlotSummary {
  int joint = 0;  // 1..4
  std::vector<PlotEvent> events;
};

Status plot_record(const std::string& csv, const PlotOptions& options, PlotFiles* files, PlotSummary* summary);

}  // namespace comanip::can_tool
