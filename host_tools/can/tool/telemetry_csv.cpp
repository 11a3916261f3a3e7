#include "host_tools/can/tool/telemetry_csv.hpp"

#include <fmt/format.h>

namespace comanip::can_tool {

namespace {
bool insertion(int joint) { return joint == kJoints - 1; }
}  // namespace

std::string joint_column(const std::string& signal, int joint) {
  const bool lin = insertion(joint);
  // Joints are numbered 1-4 in every file and message of the project (the simulator's
  // signals.csv: sim_host/runner/signal_log.cpp), so tau_s1_Nm is the yaw joint's in both.
  std::string unit;
  if (signal == "tau_s" || signal == "tau_e" || signal == "tau_d" || signal == "eps") unit = lin ? "_N" : "_Nm";
  if (signal == "q") unit = lin ? "_m" : "_rad";
  if (signal == "qd") unit = lin ? "_m_s" : "_rad_s";
  return fmt::format("{}{}{}", signal, joint + 1, unit);
}

std::vector<std::string> telemetry_csv_columns() {
  std::vector<std::string> c{"t_s", "seq", "lost_before", "law_status", "beta", "step_time_max_us", "overruns"};
  for (int j = 0; j < kJoints; ++j) {
    for (const char* s : {"tau_s", "tau_e", "tau_d", "eps", "duty", "q", "qd"}) c.push_back(joint_column(s, j));
  }
  c.emplace_back("state");
  c.emplace_back("faults");
  return c;
}

std::string telemetry_csv_header() {
  std::string h;
  for (const std::string& c : telemetry_csv_columns()) h += (h.empty() ? "" : ",") + c;
  return h + "\n";
}

std::string telemetry_csv_row(const TelemetrySample& s, double t0_s, const HeartbeatColumns& hb) {
  // Shortest exact decimals of the decoded floats: the file carries what came off the bus.
  std::string r = fmt::format("{:.6f},{},{},{},{},{},{}", s.time_s - t0_s, s.seq, s.lost_before, s.status.law_status,
                              s.status.beta, s.status.step_time_us, s.status.overruns);
  for (std::size_t j = 0; j < static_cast<std::size_t>(kJoints); ++j) {
    const auto& t = s.torques[j];
    const auto& m = s.motion[j];
    r += fmt::format(",{},{},{},{},{},{},{}", t.tau_s, t.tau_e, t.tau_d, m.eps, t.duty, m.q, m.qd);
  }
  r += fmt::format(",{},{}", hb.state, hb.faults);
  return r + "\n";
}

}  // namespace comanip::can_tool
