#pragma once
// `comanip-can plot FILE.csv`: the recorded torques and torque error against time, as the paper's
// Figures 6 (τ_s, τ_e, τ_d of one joint) and 7 (ε_τ = τ_d − τ_e, every joint), written as PNG
// by Debian's gnuplot (gnuplot-nox, pngcairo terminal) from a script kept beside them.
#include <string>

#include "host_tools/can/tool/status.hpp"

namespace comanip::can_tool {

struct PlotFiles {
  std::string torques, error, script;
};

// prefix: the output path without extension ("out/run1" → out/run1_torques.png ...).
Status plot_record(const std::string& csv, const std::string& prefix, int joint, PlotFiles* files);

}  // namespace comanip::can_tool
