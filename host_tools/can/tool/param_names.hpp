#pragma once
// The protocol's parameters by name ("beta", "kp[1]", "damping[4]", "telemetry_rate"; a per-joint
// one carries the joint's number 1-4: yaw, pitch, roll, insertion, as the DBC, the simulator and
// comanip-passivity number them), with the unit, range and index of each, taken from the codec's
// table (firmware/can/can_params.hpp) for the arm this tool is built for. Values are SI in the units of the table: the tool converts
// nothing ("500ms" for host_timeout is refused with the value in s to give instead).
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace comanip::can_tool {

inline constexpr int kJoints = 4;  // the RCM arm's (static_assert against law::RcmLaw::n)

struct ParamEntry {
  std::uint8_t index = 0;
  std::string name;  // display name: "kp[2]" (the pitch joint's)
  std::string unit;  // for this joint: "N.m.s/rad" for joints 1-3, "N.s/m" for the insertion (4)
  float min = 0.0f, max = 0.0f;
  int joint = -1;         // the codec's index 0-3 (the name says joint + 1); -1: one value for the arm
  bool law_gain = false;  // a law gain (staged set); else a link parameter (immediate only)
};

// In index order.
const std::vector<ParamEntry>& param_table();
const ParamEntry* find_param(std::string_view name);
const ParamEntry* find_param(std::uint8_t index);

// The table's unit text for one joint: "N.m | N" is "N.m" for the revolute joints and "N" for
// the insertion (the last joint).
std::string unit_for_joint(std::string_view table_unit, int joint);

struct Assignment {
  const ParamEntry* param = nullptr;
  float value = 0.0f;
};
struct AssignmentParse {
  std::optional<Assignment> assignment;
  std::string error;  // what is wrong and what to try
};
// "NAME=VALUE", VALUE a finite number, optionally followed by the parameter's own unit
// ("telemetry_rate=100Hz", "host_timeout=0.5 s").
AssignmentParse parse_assignment(std::string_view text);
// The words of `set`, as a user types them: NAME=VALUE, or NAME VALUE in two words (`set beta
// 0.5`), optionally followed by the parameter's unit as a word of its own (`set telemetry_rate 100
// Hz`), in any mix. The assignments in the order given, or the first error.
struct AssignmentsParse {
  std::vector<Assignment> assignments;
  std::string error;  // empty when every word was understood
};
AssignmentsParse parse_assignments(const std::vector<std::string>& words);
// The error for an unknown name, with a hint ("kp is per joint, write kp[1] .. kp[4]").
std::string unknown_param_message(std::string_view name);

// "2.5 N.m" (no unit for a dimensionless "1"), the float's shortest exact decimal.
std::string format_value(const ParamEntry& p, float value);
std::string format_number(float value);

}  // namespace comanip::can_tool
