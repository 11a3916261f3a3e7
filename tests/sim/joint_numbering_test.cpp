// One joint numbering (1-4: yaw, pitch, roll, insertion) in the simulator's signals.csv and in a
// bench recording (`comanip-can record`): for each per-joint quantity the two files carry, the
// column of the same name holds the same joint in both. Each file is written from a sample whose
// joint k holds a value that says k (10 k + the quantity's number), and the value read back under
// "tau_s1_Nm" must be the first joint's in each file.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "host_tools/can/tool/telemetry_csv.hpp"
#include "sim_host/runner/signal_log.hpp"

namespace comanip::sim {
namespace {

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> v;
  std::stringstream in(line);
  for (std::string c; std::getline(in, c, ',');) v.push_back(c);
  return v;
}

std::map<std::string, double> row_by_name(const std::string& header, const std::string& row) {
  const auto h = split(header), r = split(row);
  std::map<std::string, double> m;
  for (std::size_t i = 0; i < h.size() && i < r.size(); ++i) m[h[i]] = std::stod(r[i]);
  return m;
}

// The value that marks joint index k (0-3) of quantity number s.
float mark(int k, int s) { return static_cast<float>(10 * (k + 1) + s); }

// The quantities both files carry per joint, with the number that marks each.
const std::vector<std::pair<std::string, int>> kShared{{"tau_s", 1}, {"tau_e", 2}, {"tau_d", 3}, {"eps", 4},
                                                       {"q", 5},     {"qd", 6},    {"duty", 7}};

TEST(JointNumbering, ARecordingsColumnsNameTheSimulatorsJoints) {
  // The simulator's row.
  law::Telemetry<4> t{};
  PlantTruth truth;
  PlantEnergy energy;
  SignalRow r;
  r.telemetry = &t;
  r.truth = &truth;
  r.energy = &energy;
  for (int k = 0; k < 4; ++k) {
    const auto i = static_cast<std::size_t>(k);
    t.tau_s[i] = mark(k, 1);
    t.tau_e[i] = mark(k, 2);
    t.tau_d[i] = mark(k, 3);
    t.eps[i] = mark(k, 4);
    r.q(k) = static_cast<double>(mark(k, 5));
    r.qd(k) = static_cast<double>(mark(k, 6));
    r.applied_duty[i] = mark(k, 7);
  }
  const std::string path = (std::filesystem::temp_directory_path() / "comanip_joint_numbering_signals.csv").string();
  {
    SignalLog log;
    ASSERT_TRUE(log.open(path));
    log.write(r);
    ASSERT_TRUE(log.close());
  }
  std::ifstream in(path);
  std::string header, line;
  std::getline(in, header);
  std::getline(in, line);
  std::remove(path.c_str());
  const auto sim = row_by_name(header, line);

  // The recording's row: wire joint index k is TelemetrySample's index k.
  can_tool::TelemetrySample s{};
  for (int k = 0; k < 4; ++k) {
    const auto i = static_cast<std::size_t>(k);
    s.torques[i] = {static_cast<std::uint8_t>(k), 0, mark(k, 1), mark(k, 2), mark(k, 3), mark(k, 7)};
    s.motion[i] = {static_cast<std::uint8_t>(k), 0, mark(k, 4), mark(k, 5), mark(k, 6)};
  }
  std::string rec_header = can_tool::telemetry_csv_header();
  rec_header.pop_back();  // the newline
  std::string rec_row = can_tool::telemetry_csv_row(s, 0.0);
  rec_row.pop_back();
  const auto rec = row_by_name(rec_header, rec_row);

  for (const auto& [quantity, n] : kShared) {
    for (int k = 0; k < 4; ++k) {
      const std::string name = can_tool::joint_column(quantity, k);
      ASSERT_TRUE(sim.count(name)) << name << " is not a column of signals.csv: " << header;
      ASSERT_TRUE(rec.count(name)) << name << " is not a column of the recording: " << rec_header;
      EXPECT_EQ(sim.at(name), static_cast<double>(mark(k, n))) << name;
      EXPECT_EQ(rec.at(name), static_cast<double>(mark(k, n))) << name;
    }
  }
  // Joint 1 is the first joint (index 0, the yaw) in both, by name.
  EXPECT_EQ(can_tool::joint_column("tau_s", 0), "tau_s1_Nm");
  EXPECT_EQ(sim.at("tau_s1_Nm"), 11.0);
  EXPECT_EQ(rec.at("tau_s1_Nm"), 11.0);
  EXPECT_EQ(can_tool::joint_column("q", 3), "q4_m");
  EXPECT_EQ(rec.count("tau_s0_Nm"), 0u);
}

}  // namespace
}  // namespace comanip::sim
