// Fuzz target socketcand: the socketcand text protocol (host_tools/can/transport/
// socketcand_protocol.hpp) as both ends read it: the client side (the server's `< hi >`,
// `< ok >`, `< error … >`, `< frame … >`) and the server side (`< open … >`, `< rawmode >`,
// `< send … >`): one parser for both, so one target.
//
// Input: [0] the chunk pattern, then the bytes of a TCP stream. The stream is fed to a
// StreamParser in chunks whose lengths come from [0] (1 to 16 bytes, cycling), as recv() may cut
// it anywhere. For every message out of it:
//   - it is '<' … '>' and at most the parser's limit;
//   - a frame or a send of an 11-bit id has that id and at most 8 bytes;
//   - formatted again (format_frame, format_send, format_open) and parsed, it gives the same
//     kind, frame (or bus) back: what one end writes, the other reads.
// The parser's buffer stays within its limit whatever the stream.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <string_view>

#include "host_tools/can/transport/socketcand_protocol.hpp"
#include "tests/fuzz/fuzz_support.hpp"

namespace comanip::fuzz {
namespace {

namespace sc = host_can::socketcand;

bool same_frame(const can::CanFrame& a, const can::CanFrame& b) {
  if (a.id != b.id || a.len != b.len) return false;
  for (std::size_t i = 0; i < a.len; ++i) {
    if (a.data[i] != b.data[i]) return false;
  }
  return true;
}

// crashes/socketcand/frame_time_1e20: format_frame converted a time of 2^63 s or more to long long
// (undefined), fixed since (such a time is written as 0): a regression input of the replay test.

void check_message(const sc::Message& m, std::size_t max_message) {
  FUZZ_CHECK(m.raw.size() >= 2 && m.raw.front() == '<' && m.raw.back() == '>' && m.raw.size() <= max_message,
             "a message of %zu bytes out of the stream parser", m.raw.size());
  (void)sc::printable(m.raw);
  if ((m.kind == sc::Kind::kFrame || m.kind == sc::Kind::kSend) && !m.extended) {
    FUZZ_CHECK(m.frame.id <= can::kMaxStandardId && m.frame.id == m.id && m.frame.len <= 8,
               "%s: id 0x%X len %u", m.word.c_str(), m.frame.id, m.frame.len);
    const std::string again = m.kind == sc::Kind::kFrame ? sc::format_frame(m.frame, m.time_s) : sc::format_send(m.frame);
    const sc::Message back = sc::parse_message(again);
    FUZZ_CHECK(back.kind == m.kind && !back.extended && same_frame(back.frame, m.frame),
               "'%s' formatted as '%s' does not parse back", m.raw.c_str(), again.c_str());
  }
  if (m.kind == sc::Kind::kOpen) {
    FUZZ_CHECK(sc::valid_bus_name(m.bus), "open of an invalid bus name");
    const sc::Message back = sc::parse_message(sc::format_open(m.bus));
    FUZZ_CHECK(back.kind == sc::Kind::kOpen && back.bus == m.bus, "open '%s' does not parse back", m.bus.c_str());
  }
  if (m.kind == sc::Kind::kError) {
    const sc::Message back = sc::parse_message(sc::format_error(m.text));
    FUZZ_CHECK(back.kind == sc::Kind::kError, "format_error of '%s' is not an error message", m.text.c_str());
  }
}

}  // namespace
}  // namespace comanip::fuzz

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace comanip::fuzz;
  if (size < 1) return -1;
  const std::uint8_t pattern = data[0];
  const std::string_view stream(reinterpret_cast<const char*>(data + 1), size - 1);
  // The whole stream as one message too (parse_message takes any bytes).
  (void)sc::parse_message(stream);
  constexpr std::size_t kMax = sc::StreamParser::kDefaultMaxMessage;
  sc::StreamParser parser(kMax);
  std::size_t at = 0;
  for (unsigned k = 0; at < stream.size(); ++k) {
    const std::size_t n = 1u + ((pattern >> (k % 4u * 2u)) & 3u) * 5u;  // 1, 6, 11 or 16 bytes
    parser.feed(stream.substr(at, n));
    at += n;
    FUZZ_CHECK(parser.buffered() <= kMax, "the parser buffers %zu bytes", parser.buffered());
    sc::Message m;
    while (parser.next(m)) check_message(m, kMax);
  }
  return 0;
}
