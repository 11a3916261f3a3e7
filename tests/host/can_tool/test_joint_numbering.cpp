// Joints are numbered 1-4 (yaw, pitch, roll, insertion) in everything a person reads: the tool's
// parameter names and the DBC's name the same parameter the same way, and the DBC's per-joint
// telemetry messages carry the joint's number, not the wire's index (docs/can-protocol.md: the
// torques of wire joint j are type 0x21 + 2j, its motion 0x22 + 2j).
#include <gtest/gtest.h>

#include <map>
#include <string>

#include "host_tools/can/dbc_spec.hpp"
#include "host_tools/can/tool/param_names.hpp"

namespace comanip::can_tool {
namespace {

TEST(JointNumbering, TheDbcAndTheToolNameEveryParameterAlike) {
  std::map<int, std::string> dbc;
  for (const can::dbc::ValueTable& t : can::dbc::value_tables())
    if (t.name == "ParamIndex")
      for (const auto& [i, name] : t.values) dbc[i] = name;
  ASSERT_FALSE(param_table().empty());
  for (const ParamEntry& p : param_table()) EXPECT_EQ(dbc[p.index], p.name) << "index " << int{p.index};
  // Index 1 is the first joint's K_p (beta is 0, then 5 gains per joint: docs/can-protocol.md).
  EXPECT_EQ(dbc[1], "kp[1]");
  EXPECT_EQ(dbc[18], "damping[4]");
}

TEST(JointNumbering, TheDbcsTelemetryMessagesCarryTheJointsNumber) {
  std::map<int, std::string> by_type;
  for (const can::dbc::Message& m : can::dbc::messages()) by_type[m.type] = m.name;
  EXPECT_EQ(by_type[0x21], "TelemetryTorques1");  // wire joint 0, the yaw
  EXPECT_EQ(by_type[0x22], "TelemetryMotion1");
  EXPECT_EQ(by_type[0x27], "TelemetryTorques4");  // 0x21 + 2 x 3: the insertion
  EXPECT_EQ(by_type[0x28], "TelemetryMotion4");
  for (const can::dbc::Message& m : can::dbc::messages()) {
    EXPECT_EQ(m.name.find("Torques0"), std::string::npos) << m.name;
    EXPECT_EQ(m.comment.find("joint 0"), std::string::npos) << m.comment;
  }
}

}  // namespace
}  // namespace comanip::can_tool
