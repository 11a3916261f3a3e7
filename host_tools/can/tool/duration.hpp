#pragma once
// Durations on the command line: "2s", "500ms", "1.5s", "2min". A bare number is refused: "10"
// could be seconds or milliseconds, and a tuning tool should not guess which.
#include <optional>
#include <string>
#include <string_view>

namespace comanip::can_tool {

struct DurationParse {
  std::optional<double> seconds;  // set when the text parsed
  std::string error;              // else what is wrong, and an example
};

DurationParse parse_duration(std::string_view text);

}  // namespace comanip::can_tool
