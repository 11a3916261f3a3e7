#pragma once
// The socketcand text protocol (linux-can/socketcand, doc/protocol.md), the part a raw-mode client
// and our simulated bus's server need: parsing one message, splitting a TCP byte stream into
// messages, and formatting the messages we send. Both ends of the protocol live here so the client
// transport and the server cannot drift apart.
//
// Every message is ASCII between '<' and '>', words separated by spaces:
//   server → client   < hi >   < ok >   < error TEXT >   < echo >
//                     < frame ID SEC.USEC HEXDATA >     (raw mode; HEXDATA without spaces)
//   client → server   < open BUS >   < rawmode >   < bcmmode >   < echo >
//                     < send ID LEN B0 B1 … >           (LEN decimal, bytes hex, spaces between)
// IDs are hex; socketcand writes standard ids with 3 digits and extended ones with 8, and takes an
// 8-digit id as extended whatever its value. The parser is liberal in what it takes (either hex
// case, 1- or 2-digit bytes as python-can writes them, repeated spaces, frame data with or
// without spaces) and the formatter writes exactly what socketcand itself writes.
#include <cstddef>
#include <cstdint>
#include <deque>
#include <string>
#include <string_view>

#include "firmware/can/can_frame.hpp"

namespace comanip::host_can::socketcand {

enum class Kind {
  kHi,         // < hi >                  the server's greeting
  kOk,         // < ok >
  kError,      // < error TEXT >          `text` holds TEXT (a refusal, or an error frame's class)
  kEcho,       // < echo >
  kOpen,       // < open BUS >            `bus`
  kRawMode,    // < rawmode >
  kBcmMode,    // < bcmmode >
  kFrame,      // < frame ID SEC.USEC HEXDATA >   `id`, `extended`, `frame`, `time_s`
  kSend,       // < send ID LEN B0 … >            `id`, `extended`, `frame`
  kUnknown,    // a well-formed message with another first word (rtr, fdframe, add, stat, …)
  kMalformed,  // a known word with arguments that do not parse; `text` says what is wrong
};

struct Message {
  Kind kind = Kind::kUnknown;
  std::string word;      // the first word as received ("frame", "send", "fdframe", …)
  std::string text;      // kError: the rest of the message; kMalformed: the reason
  std::string bus;       // kOpen
  std::uint32_t id = 0;  // kFrame / kSend: the identifier as written (up to 29 bits)
  bool extended = false; // 8 hex digits, or above 0x7FF: not a frame of our 11-bit bus
  can::CanFrame frame{}; // kFrame / kSend with !extended: id, len, data
  double time_s = 0.0;   // kFrame: SEC.USEC
  std::string raw;       // the whole message as received, '<' to '>' (for error messages)
};

// One message, `raw` from its '<' to its '>' inclusive.
Message parse_message(std::string_view raw);

// A message for an error text: "< foo >" at most `max` characters, the rest elided, non-printable
// bytes as '?'. What a user is shown when something unexpected arrives.
std::string printable(std::string_view bytes, std::size_t max = 80);

// Splits a TCP byte stream into messages. Takes chunks as they come from recv(): a message split
// across reads, several in one read, bytes outside '<' … '>' (skipped and counted). A '<' inside an
// open message starts a new one (the open one was cut short and is counted as garbage). A message
// longer than `max_message` bytes is dropped and counted, and everything up to the next '<' is
// skipped: a peer that never sends '>' cannot make us buffer without limit.
class StreamParser {
 public:
  // socketcand's own longest raw-mode message is ~55 bytes; its buffer is a few hundred.
  static constexpr std::size_t kDefaultMaxMessage = 256;
  explicit StreamParser(std::size_t max_message = kDefaultMaxMessage) : max_message_(max_message) {}

  void feed(std::string_view chunk);
  // The next complete message, parsed; false when none is waiting.
  bool next(Message& out);
  bool has_next() const { return !ready_.empty(); }

  std::uint64_t garbage_bytes() const { return garbage_bytes_; }  // outside any message
  std::uint64_t oversized() const { return oversized_; }          // messages over max_message
  std::size_t buffered() const { return current_.size(); }        // of an incomplete message

 private:
  std::size_t max_message_;
  enum class State { kOutside, kInside, kSkipping } state_ = State::kOutside;
  std::string current_;
  std::deque<std::string> ready_;
  std::uint64_t garbage_bytes_ = 0;
  std::uint64_t oversized_ = 0;
};

// ---- formatting: each returns one whole message, no newline -----------------------------------
inline constexpr std::string_view kHi = "< hi >";
inline constexpr std::string_view kOk = "< ok >";
inline constexpr std::string_view kRawMode = "< rawmode >";
inline constexpr std::string_view kEchoMessage = "< echo >";
// "< open can0 >".
std::string format_open(std::string_view bus);
// "< error TEXT >"; '<' and '>' in TEXT become '(' and ')' so the message stays one message.
std::string format_error(std::string_view text);
// "< frame 123 12.000345 1122AB >" as socketcand writes it (3 hex digits, microseconds, data in
// uppercase pairs; no data gives two spaces before '>', which python-can 4.1 needs). A negative or
// non-finite time goes out as 0.000000. The frame's id and len must be valid (≤ 0x7FF, ≤ 8).
std::string format_frame(const can::CanFrame& frame, double time_s);
// "< send 123 3 11 22 AB >" (what socketcand's own client writes, uppercase).
std::string format_send(const can::CanFrame& frame);

// A bus name socketcand accepts: 1..16 characters, none of them space, '<' or '>'.
bool valid_bus_name(std::string_view bus);

}  // namespace comanip::host_can::socketcand
