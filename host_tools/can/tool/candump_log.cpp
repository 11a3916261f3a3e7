#include "host_tools/can/tool/candump_log.hpp"

#include <fmt/format.h>

#include <cmath>
#include <istream>
#include <ostream>
#include <sstream>
#include <vector>

#include "host_tools/can/tool/frame_text.hpp"

namespace comanip::can_tool {

namespace {
int hex_digit(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}
bool parse_hex(const std::string& s, std::uint32_t& v) {
  if (s.empty() || s.size() > 8) return false;
  v = 0;
  for (const char c : s) {
    const int d = hex_digit(c);
    if (d < 0) return false;
    v = (v << 4) | static_cast<std::uint32_t>(d);
  }
  return true;
}
LogLine error(std::string why) {
  LogLine l;
  l.kind = LogLine::Kind::kError;
  l.error = std::move(why);
  return l;
}
// The id field: 3 hex digits (11-bit) or 8 (29-bit).
bool parse_id(const std::string& s, LogLine& l, std::string& why) {
  std::uint32_t id = 0;
  if ((s.size() != 3 && s.size() != 8) || !parse_hex(s, id)) {
    why = fmt::format("'{}' is not a CAN id (3 hex digits, or 8 for an extended id)", s);
    return false;
  }
  l.extended = s.size() == 8;
  if (!l.extended && id > can::kMaxStandardId) {
    why = fmt::format("id {} is above 7FF", s);
    return false;
  }
  l.id = id;
  l.frame.id = static_cast<std::uint16_t>(id & can::kMaxStandardId);
  return true;
}
}  // namespace

LogLine parse_candump_line(const std::string& line) {
  std::istringstream in(line);
  std::vector<std::string> tok;
  for (std::string t; in >> t;) tok.push_back(t);
  LogLine l;
  if (tok.empty()) return l;
  std::size_t k = 0;
  if (tok[0].front() == '(') {
    if (tok[0].back() != ')' || tok[0].size() < 3) return error(fmt::format("'{}' is not a (time)", tok[0]));
    l.time = tok[0].substr(1, tok[0].size() - 2);
    ++k;
  }
  if (k + 1 >= tok.size()) return error("expected an interface and a frame after the time");
  l.iface = tok[k++];
  const std::string& f = tok[k++];
  std::string why;
  l.kind = LogLine::Kind::kFrame;
  if (const auto hash = f.find('#'); hash != std::string::npos) {
    // candump -l: ID#DATA, ID#R (remote), ID##FDATA (CAN FD).
    if (!parse_id(f.substr(0, hash), l, why)) return error(why);
    const std::string data = f.substr(hash + 1);
    if (!data.empty() && (data[0] == 'R' || data[0] == 'r')) {
      l.remote = true;
      return l;
    }
    if (!data.empty() && data[0] == '#') return error("a CAN FD frame: this protocol is classic CAN");
    if (data.size() % 2 != 0 || data.size() > 16) return error(fmt::format("'{}': data is 0 to 8 bytes of 2 hex digits", data));
    l.frame.len = static_cast<std::uint8_t>(data.size() / 2);
    for (std::size_t i = 0; i < l.frame.len; ++i) {
      const int hi = hex_digit(data[2 * i]), lo = hex_digit(data[2 * i + 1]);
      if (hi < 0 || lo < 0) return error(fmt::format("'{}' is not hex data", data));
      l.frame.data[i] = static_cast<std::uint8_t>(hi * 16 + lo);
    }
    if (k != tok.size()) return error("unexpected text after the frame");
    return l;
  }
  // Screen format: ID [LEN] B0 B1 ... ("remote request" for a remote frame).
  if (!parse_id(f, l, why)) return error(why);
  if (k >= tok.size()) return error("expected [LEN] after the id");
  const std::string& len = tok[k++];
  if (len.size() != 3 || len.front() != '[' || len.back() != ']' || len[1] < '0' || len[1] > '8')
    return error(fmt::format("'{}' is not a length [0] .. [8]", len));
  l.frame.len = static_cast<std::uint8_t>(len[1] - '0');
  if (k < tok.size() && tok[k] == "remote") {
    l.remote = true;
    return l;
  }
  if (tok.size() - k != l.frame.len)
    return error(fmt::format("length [{}] but {} data bytes", l.frame.len, tok.size() - k));
  for (std::size_t i = 0; i < l.frame.len; ++i) {
    std::uint32_t b = 0;
    if (tok[k + i].size() != 2 || !parse_hex(tok[k + i], b)) return error(fmt::format("'{}' is not a byte", tok[k + i]));
    l.frame.data[i] = static_cast<std::uint8_t>(b);
  }
  return l;
}

std::string candump_log_line(double time_s, const std::string& iface, const can::CanFrame& f) {
  // Whole microseconds, as candump's struct timeval: no rounding up to "x.1000000".
  const auto us = static_cast<long long>(std::llround(time_s * 1e6));
  std::string s = fmt::format("({}.{:06}) {} {:03X}#", us / 1000000, us % 1000000, iface, f.id);
  for (std::size_t i = 0; i < f.len && i < f.data.size(); ++i) s += fmt::format("{:02X}", f.data[i]);
  return s;
}

DecodeCounts decode_candump(std::istream& in, const std::string& name, std::ostream& out, std::ostream& err) {
  DecodeCounts c;
  std::string line;
  for (std::size_t number = 1; std::getline(in, line); ++number) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const LogLine l = parse_candump_line(line);
    if (l.kind == LogLine::Kind::kBlank) continue;
    if (l.kind == LogLine::Kind::kError) {
      ++c.malformed_lines;
      err << fmt::format("{}:{}: {}: {}\n", name, number, l.error, line);
      continue;
    }
    ++c.frames;
    std::string head = l.time ? fmt::format("({}) {}", *l.time, l.iface) : l.iface;
    if (l.extended) {
      out << fmt::format("{} {:08X} extended id: not a comanip frame\n", head, l.id);
    } else if (l.remote) {
      out << fmt::format("{} {:03X} remote frame: not a comanip frame\n", head, l.frame.id);
    } else {
      out << fmt::format("{} {}  {}\n", head, frame_raw(l.frame), frame_text(l.frame));
    }
  }
  return c;
}

}  // namespace comanip::can_tool
