#include "host_tools/can/tool/duration.hpp"

#include <cmath>
#include <cstdlib>
#include <string>

namespace comanip::can_tool {

DurationParse parse_duration(std::string_view text) {
  const std::string s(text);
  DurationParse r;
  const auto bad = [&](const std::string& why) {
    r.error = "bad duration '" + s + "': " + why + " (examples: 2s, 500ms, 1.5s, 2min)";
    return r;
  };
  if (s.empty()) return bad("empty");
  const char* begin = s.c_str();
  char* end = nullptr;
  const double v = std::strtod(begin, &end);
  if (end == begin) return bad("no number");
  const std::string unit(end);
  double scale = 0.0;
  if (unit == "s") {
    scale = 1.0;
  } else if (unit == "ms") {
    scale = 1e-3;
  } else if (unit == "min") {
    scale = 60.0;
  } else if (unit.empty()) {
    return bad("no unit");
  } else {
    return bad("unknown unit '" + unit + "'");
  }
  if (!std::isfinite(v) || v < 0.0) return bad("not a finite, non-negative number");
  r.seconds = v * scale;
  return r;
}

}  // namespace comanip::can_tool
