#include "host_tools/can/tool/plot.hpp"

#include <fmt/format.h>

#include <cstdlib>
#include <fstream>
#include <sstream>
#include <vector>

#include "host_tools/can/tool/param_names.hpp"
#include "host_tools/can/tool/telemetry_csv.hpp"

namespace comanip::can_tool {

namespace {
// gnuplot strings are single-quoted: a quote is doubled.
std::string gp_quoted(const std::string& s) {
  std::string q = "'";
  for (const char c : s) q += c == '\'' ? std::string("''") : std::string(1, c);
  return q + "'";
}
std::string sh_quoted(const std::string& s) {
  std::string q = "'";
  for (const char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}
}  // namespace

Status plot_record(const std::string& csv, const std::string& prefix, int joint, PlotFiles* files) {
  std::ifstream in(csv);
  std::string header;
  if (!in || !std::getline(in, header)) {
    return Status::fail(ExitCode::kIoError, fmt::format("cannot read {}: not there, or empty", csv));
  }
  std::vector<std::string> cols;
  std::istringstream hs(header);
  for (std::string c; std::getline(hs, c, ',');) cols.push_back(c);
  // gnuplot columns are 1-based.
  const auto col = [&cols](const std::string& name) -> int {
    for (std::size_t i = 0; i < cols.size(); ++i) {
      if (cols[i] == name) return static_cast<int>(i) + 1;
    }
    return 0;
  };
  if (joint < 0 || joint >= kJoints) {
    return Status::fail(ExitCode::kUsage, fmt::format("--joint {}: the arm has joints 0 .. {}", joint, kJoints - 1));
  }
  std::vector<std::string> needed{"t_s", joint_column("tau_s", joint), joint_column("tau_e", joint),
                                  joint_column("tau_d", joint)};
  for (int j = 0; j < kJoints; ++j) needed.push_back(joint_column("eps", j));
  for (const std::string& n : needed) {
    if (col(n) == 0) {
      return Status::fail(ExitCode::kUsage,
                          fmt::format("{} has no column {}: is it a file from `comanip-can record`?", csv, n));
    }
  }
  const PlotFiles f{prefix + "_torques.png", prefix + "_error.png", prefix + "_plots.gp"};
  const std::string unit = joint == kJoints - 1 ? "N" : "N.m";
  std::ofstream gp(f.script);
  gp << "# comanip-can plot: the paper's Figures 6 and 7 from " << csv << "\n"
     << "set datafile separator ','\n"
     << "set terminal pngcairo size 1000,420 font ',10' noenhanced\n"
     << "set grid\nset key outside right\nset xlabel 't (s)'\n"
     << "set output " << gp_quoted(f.torques) << "\n"
     << "set title " << gp_quoted(fmt::format("{}: torques on joint {} (Figure 6)", csv, joint)) << "\n"
     << "set ylabel '" << unit << "'\n"
     << "plot " << gp_quoted(csv) << " using 1:" << col(joint_column("tau_s", joint))
     << " skip 1 with lines title 'tau_s (surgeon)', '' using 1:" << col(joint_column("tau_e", joint))
     << " skip 1 with lines title 'tau_e (organ)', '' using 1:" << col(joint_column("tau_d", joint))
     << " skip 1 with lines title 'tau_d (desired)'\n"
     << "set output " << gp_quoted(f.error) << "\n"
     << "set title " << gp_quoted(fmt::format("{}: torque error eps = tau_d - tau_e (Figure 7)", csv)) << "\n"
     << "set ylabel 'N.m (joint " << kJoints - 1 << ": N)'\nplot ";
  for (int j = 0; j < kJoints; ++j) {
    gp << (j == 0 ? gp_quoted(csv) : std::string(", ''")) << " using 1:" << col(joint_column("eps", j))
       << " skip 1 with lines title 'joint " << j << (j == kJoints - 1 ? " (N)'" : "'");
  }
  gp << "\n";
  gp.close();
  if (!gp) return Status::fail(ExitCode::kIoError, fmt::format("cannot write {}", f.script));
  const int rc = std::system(("gnuplot " + sh_quoted(f.script)).c_str());
  if (rc != 0) {
    return Status::fail(ExitCode::kIoError,
                        fmt::format("gnuplot failed (status {}) on {}; is gnuplot-nox installed?", rc, f.script));
  }
  if (files != nullptr) *files = f;
  return Status::success();
}

}  // namespace comanip::can_tool
