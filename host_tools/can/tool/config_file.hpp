#pragma once
// The board's configuration as a human-edited TOML file (docs/can-tool.md, "load-config"): every
// field of law::walk_config_fields (firmware/law/law_config_fields.hpp) under its dotted name —
// `sensor1.calibration[2][5]` is row 2, column 5 of `calibration` in table `[sensor1]`,
// `motors[3].torque_constant_NmA` the key of the 4th `[[motors]]` table. Every field is required
// (a missing calibration must not quietly become the reference arm's); the sensors' biases are the
// board's tare's and may not appear. A file that names an unknown key, gives a wrong type, a
// value out of the field's type, or a set law::validate refuses, is refused with the file, the
// line and the key.
#include <optional>
#include <string>

#include "firmware/law/law_config_fields.hpp"

namespace comanip::can_tool {

struct ConfigFileResult {
  std::optional<law::RcmConfig> config;  // set on success
  std::string error;                     // "FILE:LINE: key 'K': what" otherwise
  bool io_error = false;                 // the file could not be read (exit 9 rather than 2)
};

// `text` read as the file `name`. Validated with law::validate against the reference gains (the
// board validates again with its own gains and asks the passivity gate).
ConfigFileResult parse_config_toml(const std::string& text, const std::string& name);
ConfigFileResult read_config_file(const std::string& path);

// The whole configuration `c` as a commented TOML file (every field, units in the comments; the
// tare's biases left out): what `comanip-can config-template` prints.
std::string config_template(const law::RcmConfig& c);

}  // namespace comanip::can_tool
