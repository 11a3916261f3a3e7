#pragma once
// candump's output, read back: the log format of `candump -l` ("(1700000000.123456) can0
// 041#0102") and the default screen format ("  can0  041   [2]  01 02", with or without a
// "(time)" in front from -t a). `comanip-can decode` prints each frame decoded with the protocol.
// And written: candump_log_line, the one writer of the log format (`comanip-sim serve --log`).
#include <cstdint>
#include <iosfwd>
#include <optional>
#include <string>

#include "firmware/can/can_frame.hpp"

namespace comanip::can_tool {

struct LogLine {
  enum class Kind { kFrame, kBlank, kError };
  Kind kind = Kind::kBlank;
  std::optional<std::string> time;  // as written ("1700000000.123456"), to print it unchanged
  std::string iface;
  can::CanFrame frame{};
  std::uint32_t id = 0;   // as written (29 bits for an extended id; frame.id holds 11-bit ones)
  bool extended = false;  // a 29-bit id: not this protocol's
  bool remote = false;    // a remote frame: not this protocol's
  std::string error;      // kError: what does not parse
};

LogLine parse_candump_line(const std::string& line);

// One line of `candump -l`'s log for frame `f` received at `time_s` (seconds since the epoch, as
// candump writes them: microseconds, 6 decimals) on `iface`: "(1700000000.123456) can0 041#0102",
// no newline. parse_candump_line reads it back to the same frame.
std::string candump_log_line(double time_s, const std::string& iface, const can::CanFrame& f);

struct DecodeCounts {
  std::size_t frames = 0, malformed_lines = 0;
};
// Reads every line of `in`, writes one decoded line per frame to `out` and one message per
// malformed line (with its number, "LOG:12: ...") to `err`.
DecodeCounts decode_candump(std::istream& in, const std::string& name, std::ostream& out, std::ostream& err);

}  // namespace comanip::can_tool
