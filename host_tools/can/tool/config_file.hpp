#pragma once
// The board's configuration as a human-edited TOML file (docs/can-tool.md, "load-config"): every
// field of law::walk_config_fields (firmware/law/law_config_fields.hpp) under its dotted name —
// `sensor1.calibration[2][5]` is row 2, column 5 of `calibration` in table `[sensor1]`,
// `motors[3].torque_constant_NmA` the key of the 4th `[[motors]]` table. Every field is required
// (a missing calibration must not quietly become the reference arm's); the sensors' biases are the
// board's tare's and may not appear. A file that names an unknown key, gives a wrong type, a
// value out of the field's type, or a set law::validate refuses, is refused with the file, the
// line and the key.
//
// The same file may carry the law's gains, [gains] (docs/scenarios.md, "One file for the three
// tools"): a gain by its name, a per-joint one as one number or a list of 4 (joints 1-4), loaded
// after the configuration as one staged set. A file with [gains] and no configuration key loads
// the gains alone. The tables the simulator and comanip-passivity read ([controller], [scenario],
// [plant], [organ], [surgeon], [[beta_schedule]]) are left to them; any other unknown key is refused.
#include <optional>
#include <string>
#include <vector>

#include "firmware/law/law_config_fields.hpp"
#include "host_tools/can/tool/param_names.hpp"

namespace comanip::can_tool {

struct ConfigFileResult {
  std::optional<law::RcmConfig> config;  // set on success when the file has a configuration
  std::string error;                     // "FILE:LINE: key 'K': what" otherwise
  bool io_error = false;                 // the file could not be read (exit 9 rather than 2)
  std::vector<Assignment> gains;         // [gains], in the table's order, one per joint for a per-joint gain
  bool ok() const { return error.empty() && (config || !gains.empty()); }
};

// The top-level tables this tool leaves to the simulator and comanip-passivity.
bool other_tools_table(const std::string& key);

// `text` read as the file `name`. Validated with law::validate against the reference gains (the
// board validates again with its own gains and asks the passivity gate).
ConfigFileResult parse_config_toml(const std::string& text, const std::string& name);
ConfigFileResult read_config_file(const std::string& path);

// The whole configuration `c` as a commented TOML file (every field, units in the comments; the
// tare's biases left out): what `comanip-can config-template` prints.
std::string config_template(const law::RcmConfig& c);

}  // namespace comanip::can_tool
