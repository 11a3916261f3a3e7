// The sensor-residual detector (firmware/app/sensor_residual_detector.hpp, docs/safety.md "The two
// sensors disagreeing") over the shipped scenarios: every scenario file without a [[faults]] entry
// runs for its whole duration (at its seed, and the next COMANIP_RESIDUAL_SEEDS − 1 with that
// variable set; COMANIP_RESIDUAL_MAX_S caps the duration), and no run latches sensor_residual or
// comes within 2.5× of a threshold. The peaks it prints are the figures docs/safety.md quotes.
#include <gtest/gtest.h>

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <variant>
#include <vector>

#include "firmware/app/joint_controller.hpp"
#include "sim_host/runner/scenario_run.hpp"
#include "sim_host/scenario/scenario_file.hpp"

namespace comanip::sim {
namespace {

std::vector<std::string> scenario_files() {
  std::vector<std::string> out;
  for (const auto& e : std::filesystem::directory_iterator(COMANIP_SCENARIO_DIR))
    if (e.path().extension() == ".toml") out.push_back(e.path().string());
  std::sort(out.begin(), out.end());
  return out;
}

TEST(SensorResidualScenarios, NoFaultFreeRunComesNearTheThreshold) {
  const char* seeds_env = std::getenv("COMANIP_RESIDUAL_SEEDS");
  const int seeds = seeds_env != nullptr ? std::atoi(seeds_env) : 1;
  const char* max_s_env = std::getenv("COMANIP_RESIDUAL_MAX_S");
  const double max_s = max_s_env != nullptr ? std::atof(max_s_env) : 1e9;
  std::array<double, 4> worst{};
  for (const std::string& path : scenario_files()) {
    ScenarioOrError loaded = load_scenario_file(path);
    ASSERT_TRUE(std::holds_alternative<Scenario>(loaded)) << path;
    Scenario s = std::get<Scenario>(loaded);
    if (!s.faults.empty()) continue;  // an injected fault's run is fault_injection_test's
    s.duration_s = std::min(s.duration_s, max_s);
    const std::uint64_t seed0 = s.seed;
    for (int k = 0; k < seeds; ++k) {
      s.seed = seed0 + static_cast<std::uint64_t>(k);
      const RunResult r = run_scenario(s);
      if (r.board_not_up) {
        fmt::print("{} seed {}: not armed ({})\n", s.name, s.seed, r.error);
        continue;
      }
      ASSERT_TRUE(r.error.empty()) << path << ": " << r.error;
      const auto& p = r.summary.sensor_residual_peak;
      fmt::print("{:28s} seed {:2d} {:6.1f} s: |r| peak {:.4f} {:.4f} {:.4f} N.m {:.4f} N  faults {:#x}\n", s.name,
                 s.seed, s.duration_s, p[0], p[1], p[2], p[3], r.summary.board_faults);
      for (std::size_t j = 0; j < 4; ++j) worst[j] = std::max(worst[j], p[j]);
      EXPECT_EQ(r.summary.board_faults & app::kFaultSensorResidual, 0u) << s.name << " seed " << s.seed;
    }
  }
  fmt::print("worst |r|: {:.4f} {:.4f} {:.4f} N.m {:.4f} N\n", worst[0], worst[1], worst[2], worst[3]);
  // The margin docs/safety.md states: every threshold at least 2.5 times the largest fault-free
  // peak (3.1 the least, at the measurement there).
  const app::AppConfig config{};
  for (std::size_t j = 0; j < 4; ++j) {
    EXPECT_GT(worst[j], 0.0) << "joint " << j + 1 << ": the observer never ran";
    EXPECT_LT(2.5 * worst[j], static_cast<double>(config.residual_threshold[j])) << "joint " << j + 1;
  }
}

}  // namespace
}  // namespace comanip::sim
