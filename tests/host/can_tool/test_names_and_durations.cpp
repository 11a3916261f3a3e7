// Parameters by name (index, unit, range from docs/can-protocol.md's table) and durations.
#include <gtest/gtest.h>

#include "host_tools/can/tool/duration.hpp"
#include "host_tools/can/tool/param_names.hpp"

namespace comanip::can_tool {
namespace {

TEST(CanToolNames, IndicesUnitsAndRangesAsTheDocsTable) {
  // docs/can-protocol.md's table has indices 0..23; the link may add parameters after them.
  ASSERT_GE(param_table().size(), 24u);
  const ParamEntry* beta = find_param("beta");
  ASSERT_NE(beta, nullptr);
  EXPECT_EQ(beta->index, 0);
  EXPECT_EQ(beta->unit, "1");
  EXPECT_EQ(beta->min, 0.01f);
  EXPECT_EQ(beta->max, 1.0f);
  EXPECT_TRUE(beta->law_gain);
  // Joints numbered 1-4 (yaw, pitch, roll, insertion): kp[1] is index 1 of docs/can-protocol.md's
  // table (the yaw joint's), ki[2] index 7 (pitch: 1 + 5 + 1).
  EXPECT_EQ(find_param("kp[1]")->index, 1);
  EXPECT_EQ(find_param("kp[1]")->joint, 0);
  EXPECT_EQ(find_param("ki[2]")->index, 7);
  EXPECT_EQ(find_param("ki[2]")->unit, "1/s");
  // Units split per joint: revolute joints 1-3, the insertion is joint 4.
  EXPECT_EQ(find_param("damping[1]")->unit, "N.m.s/rad");
  EXPECT_EQ(find_param("damping[4]")->index, 18);
  EXPECT_EQ(find_param("damping[4]")->unit, "N.s/m");
  EXPECT_EQ(find_param("torque_limit[3]")->unit, "N.m");
  EXPECT_EQ(find_param("torque_limit[4]")->unit, "N");
  EXPECT_EQ(find_param("organ_force_limit")->index, 21);
  const ParamEntry* rate = find_param("telemetry_rate");
  EXPECT_EQ(rate->index, 22);
  EXPECT_EQ(rate->unit, "Hz");
  EXPECT_EQ(rate->max, 1000.0f);
  EXPECT_FALSE(rate->law_gain);
  EXPECT_EQ(find_param("host_timeout")->index, 23);
  EXPECT_EQ(find_param("host_timeout")->unit, "s");
  EXPECT_EQ(find_param("kp"), nullptr);
  EXPECT_EQ(find_param("kp[0]"), nullptr);  // no joint 0
  EXPECT_EQ(find_param("kp[5]"), nullptr);
}

TEST(CanToolNames, AssignmentsAreSiWithNoConversion) {
  auto a = parse_assignment("kp[1]=2.5");
  ASSERT_TRUE(a.assignment);
  EXPECT_EQ(a.assignment->param->index, 1);
  EXPECT_EQ(a.assignment->value, 2.5f);
  // The parameter's own unit may be written; the value is unchanged.
  a = parse_assignment("telemetry_rate=100Hz");
  ASSERT_TRUE(a.assignment) << a.error;
  EXPECT_EQ(a.assignment->value, 100.0f);
  a = parse_assignment("host_timeout=0.5 s");
  ASSERT_TRUE(a.assignment) << a.error;
  EXPECT_EQ(a.assignment->value, 0.5f);
  // Another unit is not converted: refused, saying which unit to use.
  a = parse_assignment("host_timeout=500ms");
  EXPECT_FALSE(a.assignment);
  EXPECT_NE(a.error.find("in s"), std::string::npos) << a.error;
  a = parse_assignment("telemetry_rate=0.1kHz");
  EXPECT_FALSE(a.assignment);
  a = parse_assignment("beta=abc");
  EXPECT_FALSE(a.assignment);
  EXPECT_NE(a.error.find("not a finite number"), std::string::npos) << a.error;
  EXPECT_FALSE(parse_assignment("beta=nan").assignment);
  EXPECT_FALSE(parse_assignment("beta=inf").assignment);
  EXPECT_FALSE(parse_assignment("beta=1e39").assignment);  // beyond float
  EXPECT_FALSE(parse_assignment("beta").assignment);
  a = parse_assignment("kp=1");
  EXPECT_FALSE(a.assignment);
  EXPECT_NE(a.error.find("kp[1] .. kp[4]"), std::string::npos) << a.error;
  a = parse_assignment("gain=1");
  EXPECT_NE(a.error.find("unknown parameter 'gain'"), std::string::npos) << a.error;
}

TEST(CanToolNames, SetWordsTakeNameValueAsWellAsNameEqualsValue) {
  // `set beta 0.5` as typed, `set kp[1]=0.6 kp[3] 0.6` mixed, the unit as a word of its own.
  auto a = parse_assignments({"beta", "0.5"});
  ASSERT_TRUE(a.error.empty()) << a.error;
  ASSERT_EQ(a.assignments.size(), 1u);
  EXPECT_EQ(a.assignments[0].param->index, 0);
  EXPECT_EQ(a.assignments[0].value, 0.5f);
  a = parse_assignments({"kp[1]=0.6", "kp[3]", "0.7", "telemetry_rate", "100", "Hz", "host_timeout", "0.5"});
  ASSERT_TRUE(a.error.empty()) << a.error;
  ASSERT_EQ(a.assignments.size(), 4u);
  EXPECT_EQ(a.assignments[0].param->name, "kp[1]");
  EXPECT_EQ(a.assignments[0].param->index, 1);
  EXPECT_EQ(a.assignments[0].value, 0.6f);
  EXPECT_EQ(a.assignments[1].param->name, "kp[3]");
  EXPECT_EQ(a.assignments[1].param->index, 11);
  EXPECT_EQ(a.assignments[1].value, 0.7f);
  EXPECT_EQ(a.assignments[2].param->name, "telemetry_rate");
  EXPECT_EQ(a.assignments[2].value, 100.0f);
  EXPECT_EQ(a.assignments[3].param->name, "host_timeout");
  EXPECT_EQ(a.assignments[3].value, 0.5f);
  // A name without its value, before another assignment or at the end.
  a = parse_assignments({"beta"});
  EXPECT_NE(a.error.find("beta: no value given"), std::string::npos) << a.error;
  a = parse_assignments({"beta", "kp[1]=1"});
  EXPECT_NE(a.error.find("beta: no value given"), std::string::npos) << a.error;
  // The value word is checked as NAME=VALUE's is; another unit is still refused.
  a = parse_assignments({"beta", "half"});
  EXPECT_NE(a.error.find("'half' is not a finite number"), std::string::npos) << a.error;
  a = parse_assignments({"host_timeout", "500", "ms"});
  EXPECT_NE(a.error.find("unknown parameter 'ms'"), std::string::npos) << a.error;
  a = parse_assignments({"kp", "1"});
  EXPECT_NE(a.error.find("kp[1] .. kp[4]"), std::string::npos) << a.error;
}

TEST(CanToolNames, ValuesPrintWithTheirUnit) {
  EXPECT_EQ(format_value(*find_param("damping[4]"), 0.25f), "0.25 N.s/m");
  EXPECT_EQ(format_value(*find_param("beta"), 0.5f), "0.5");
  EXPECT_EQ(format_value(*find_param("telemetry_rate"), 400.0f), "400 Hz");
  EXPECT_EQ(format_value(*find_param("beta"), 0.1f), "0.1");  // the float's shortest decimal
}

TEST(CanToolDuration, UnitsAreRequired) {
  EXPECT_DOUBLE_EQ(*parse_duration("2s").seconds, 2.0);
  EXPECT_DOUBLE_EQ(*parse_duration("500ms").seconds, 0.5);
  EXPECT_DOUBLE_EQ(*parse_duration("1.5s").seconds, 1.5);
  EXPECT_DOUBLE_EQ(*parse_duration("2min").seconds, 120.0);
  EXPECT_DOUBLE_EQ(*parse_duration("0s").seconds, 0.0);
  for (const char* bad : {"10", "", "s", "2h", "-1s", "2 s", "1e999s", "ms"}) {
    const DurationParse d = parse_duration(bad);
    EXPECT_FALSE(d.seconds) << bad;
    EXPECT_NE(d.error.find("examples"), std::string::npos) << bad;
  }
}

}  // namespace
}  // namespace comanip::can_tool
