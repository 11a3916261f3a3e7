// [[faults]] in scenario files: each kind loads with its keys, and a bad entry is refused with the
// file, the line and the key (docs/scenarios.md, "[[faults]]").
#include <gtest/gtest.h>

#include <string>
#include <variant>

#include "sim_host/scenario/scenario_file.hpp"

namespace {

using namespace comanip::sim;

ScenarioError error_of(const std::string& text) {
  auto r = parse_scenario(text, "test.toml");
  if (std::holds_alternative<Scenario>(r)) {
    ADD_FAILURE() << "accepted:\n" << text;
    return {};
  }
  return std::get<ScenarioError>(r);
}

void expect_error(const std::string& text, int line, const std::string& key, const std::string& message) {
  const ScenarioError e = error_of(text);
  EXPECT_EQ(e.file, "test.toml");
  EXPECT_EQ(e.line, line) << e.text();
  EXPECT_EQ(e.key, key) << e.text();
  EXPECT_NE(e.message.find(message), std::string::npos) << e.text();
}

std::vector<FaultEvent> faults_of(const std::string& text) {
  auto r = parse_scenario(text, "test.toml");
  if (const auto* e = std::get_if<ScenarioError>(&r)) {
    ADD_FAILURE() << e->text();
    return {};
  }
  return std::get<Scenario>(r).faults;
}

}  // namespace

TEST(FaultEvents, EachKindLoadsWithItsKeysCountedFromOne) {
  const auto f = faults_of(R"([scenario]
duration_s = 5
[[faults]]
t_s = 1
kind = "encoder_jump"
joint = 2
counts = -500
[[faults]]
t_s = 2
kind = "sensor_saturation"
sensor = 2
gauge = 6
rail = "low"
duration_s = 0.5
[[faults]]
t_s = 3
kind = "cable_off"
sensor = 1
pull = "mid"
[[faults]]
t_s = 0
kind = "bus_undervoltage"
bus_V = 8
[[faults]]
t_s = 4
kind = "missed_interrupts"
count = 30
[[faults]]
t_s = 4.5
kind = "joint_push"
joint = 4
load = -20
)");
  ASSERT_EQ(f.size(), 6u);
  EXPECT_EQ(f[0].kind, FaultKind::kEncoderJump);
  EXPECT_EQ(f[0].joint, 1);
  EXPECT_EQ(f[0].counts, -500);
  EXPECT_EQ(f[0].line, 3);
  EXPECT_EQ(f[1].kind, FaultKind::kSensorSaturation);
  EXPECT_EQ(f[1].sensor, 1);
  EXPECT_EQ(f[1].gauge, 5);
  EXPECT_FALSE(f[1].rail_high);
  EXPECT_TRUE(f[1].active(2.0));
  EXPECT_TRUE(f[1].active(2.49));
  EXPECT_FALSE(f[1].active(2.5));
  EXPECT_EQ(f[2].pull, FaultEvent::Pull::kMid);
  EXPECT_TRUE(f[2].active(4.9));  // no duration_s: to the end
  EXPECT_DOUBLE_EQ(f[3].bus_V, 8.0);
  EXPECT_EQ(f[4].count, 30u);
  EXPECT_EQ(f[5].joint, 3);
  EXPECT_DOUBLE_EQ(f[5].load, -20.0);
}

TEST(FaultEvents, ABadEntryIsRefusedWithItsLineAndKey) {
  const std::string head = "[scenario]\nduration_s = 5\n[[faults]]\n";
  expect_error(head + "t_s = 1\nkind = \"encoder_jmp\"\n", 5, "faults[1].kind", "\"encoder_jmp\" is not one of");
  expect_error(head + "t_s = 1\n", 3, "faults[1].kind", "missing");
  expect_error(head + "kind = \"estop\"\n", 3, "faults[1].t_s", "missing");
  expect_error(head + "t_s = 5\nkind = \"estop\"\n", 4, "faults[1].t_s", "not before the end of the run");
  // A key of another kind is unknown here.
  expect_error(head + "t_s = 1\nkind = \"estop\"\njoint = 2\n", 6, "faults[1].joint", "unknown key");
  expect_error(head + "t_s = 1\nkind = \"encoder_jump\"\njoint = 5\ncounts = 500\n", 6, "faults[1].joint",
               "5 is out of range [1, 4]");
  expect_error(head + "t_s = 1\nkind = \"encoder_jump\"\njoint = 2\n", 3, "faults[1].counts", "missing or 0");
  expect_error(head + "t_s = 1\nkind = \"encoder_jump\"\njoint = 2\ncounts = 2.5\n", 7, "faults[1].counts",
               "not a whole number");
  // An event has no duration.
  expect_error(head + "t_s = 1\nkind = \"encoder_jump\"\njoint = 2\ncounts = 500\nduration_s = 1\n", 8,
               "faults[1].duration_s", "unknown key");
  expect_error(head + "t_s = 1\nkind = \"gauge_stuck\"\nsensor = 1\n", 3, "faults[1].gauge", "missing");
  expect_error(head + "t_s = 1\nkind = \"cable_off\"\nsensor = 1\npull = \"sideways\"\n", 7, "faults[1].pull",
               "is not one of");
  expect_error(head + "t_s = 1\nkind = \"bus_undervoltage\"\nbus_V = 80\n", 6, "faults[1].bus_V", "out of range");
  // A stall that reaches the watchdog (68 ms = 680 periods at 10 kHz) would reset the board.
  expect_error(head + "t_s = 1\nkind = \"missed_interrupts\"\ncount = 680\n", 6, "faults[1].count", "watchdog");
  expect_error(head + "t_s = 1\nkind = \"winding_short\"\njoint = 1\n", 3, "faults[1].resistance_ohm", "missing");
  expect_error(head + "t_s = 1\nkind = \"estop\"\n[[faults]]\nt_s = -1\nkind = \"estop\"\n", 7, "faults[2].t_s",
               "out of range");
  expect_error("faults = 3\n", 1, "faults", "expected a list of tables");
}

// Events that cannot be combined: two shorts of one winding (or two bus sags) that overlap, each
// putting back what it replaced, would leave the fault after both; stalls within a period of each
// other are one stall, which must stay short of the watchdog's 68 ms; an encoder jump beyond half
// the 16-bit counters' span wraps into another.
TEST(FaultEvents, OverlapsLongStallsAndWrappingJumpsAreRefused) {
  expect_error(R"([scenario]
duration_s = 5
[[faults]]
t_s = 1
kind = "winding_short"
joint = 2
resistance_ohm = 0.1
duration_s = 2
[[faults]]
t_s = 2
kind = "winding_short"
joint = 2
resistance_ohm = 0.2
duration_s = 2
)",
               9, "faults[2].t_s", "overlaps faults[1] (the same winding)");
  // Other windings, or one after the other: accepted.
  EXPECT_EQ(faults_of(R"([scenario]
duration_s = 5
[[faults]]
t_s = 1
kind = "winding_short"
joint = 2
resistance_ohm = 0.1
duration_s = 1
[[faults]]
t_s = 1.5
kind = "winding_short"
joint = 3
resistance_ohm = 0.1
[[faults]]
t_s = 2
kind = "winding_short"
joint = 2
resistance_ohm = 0.1
)").size(),
            3u);
  expect_error(R"([scenario]
duration_s = 5
[[faults]]
t_s = 1
kind = "bus_undervoltage"
bus_V = 8
[[faults]]
t_s = 3
kind = "bus_undervoltage"
bus_V = 9
)",
               7, "faults[2].t_s", "overlaps faults[1] (the bus voltage)");
  // 400 + 400 periods at 10 kHz, back to back: 80 ms, one stall past the watchdog.
  expect_error(R"([scenario]
duration_s = 5
[[faults]]
t_s = 1
kind = "missed_interrupts"
count = 400
[[faults]]
t_s = 1.04
kind = "missed_interrupts"
count = 400
)",
               7, "faults[2].count", "reaches the watchdog's 68 ms");
  EXPECT_EQ(faults_of(R"([scenario]
duration_s = 5
[[faults]]
t_s = 1
kind = "missed_interrupts"
count = 400
[[faults]]
t_s = 1.1
kind = "missed_interrupts"
count = 400
)").size(),
            2u);
  expect_error(R"([scenario]
duration_s = 5
[[faults]]
t_s = 1
kind = "encoder_jump"
joint = 2
counts = 40000
)",
               7, "faults[1].counts", "out of range [-32767, 32767]");
}

// sensor_offset: its sensor (from 1), a force in the sensor's frame and a gain; an entry that
// changes nothing (no force, gain 1) is refused on `force`.
TEST(FaultEvents, SensorOffsetTakesAForceAndAGain) {
  const auto f = faults_of(R"([scenario]
duration_s = 5
[[faults]]
t_s = 1
kind = "sensor_offset"
sensor = 2
force = [0.5, -1, 2]
duration_s = 0.5
[[faults]]
t_s = 2
kind = "sensor_offset"
sensor = 1
gain = 1.5
)");
  ASSERT_EQ(f.size(), 2u);
  EXPECT_EQ(f[0].kind, FaultKind::kSensorOffset);
  EXPECT_EQ(f[0].sensor, 1);
  EXPECT_EQ(f[0].force_N, Eigen::Vector3d(0.5, -1.0, 2.0));
  EXPECT_EQ(f[0].gain, 1.0);
  EXPECT_EQ(f[0].duration_s, 0.5);
  EXPECT_EQ(f[1].sensor, 0);
  EXPECT_TRUE(f[1].force_N.isZero(0.0));
  EXPECT_EQ(f[1].gain, 1.5);
  expect_error("[scenario]\nduration_s = 5\n[[faults]]\nt_s = 1\nkind = \"sensor_offset\"\nsensor = 1\n", 3, "faults[1].force",
               "missing");
  expect_error("[scenario]\nduration_s = 5\n[[faults]]\nt_s = 1\nkind = \"sensor_offset\"\nsensor = 1\nforce = [0, 0, 200]\n",
               7, "faults[1].force", "out of range [-100, 100]");
}
