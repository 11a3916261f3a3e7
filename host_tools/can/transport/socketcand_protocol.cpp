#include "host_tools/can/transport/socketcand_protocol.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <vector>

namespace comanip::host_can::socketcand {
namespace {

bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n'; }

std::vector<std::string_view> split_words(std::string_view s) {
  std::vector<std::string_view> words;
  std::size_t i = 0;
  while (i < s.size()) {
    while (i < s.size() && is_space(s[i])) ++i;
    const std::size_t start = i;
    while (i < s.size() && !is_space(s[i])) ++i;
    if (i > start) words.push_back(s.substr(start, i - start));
  }
  return words;
}

// The whole token must be hex digits (from_chars takes no sign or 0x prefix, either case).
bool parse_hex(std::string_view token, std::uint32_t& out) {
  if (token.empty() || token.size() > 8) return false;
  const auto [end, ec] = std::from_chars(token.data(), token.data() + token.size(), out, 16);
  return ec == std::errc{} && end == token.data() + token.size();
}

bool parse_byte(std::string_view token, std::uint8_t& out) {
  std::uint32_t v = 0;
  if (token.size() > 2 || !parse_hex(token, v)) return false;
  out = static_cast<std::uint8_t>(v);
  return true;
}

Message malformed(Message m, std::string why) {
  m.kind = Kind::kMalformed;
  m.text = std::move(why);
  return m;
}

// ID as socketcand reads it: hex; 8 digits mean an extended frame whatever the value.
bool parse_id(std::string_view token, Message& m) {
  if (!parse_hex(token, m.id) || m.id > 0x1FFFFFFFu) return false;
  m.extended = token.size() == 8 || m.id > can::kMaxStandardId;
  if (!m.extended) m.frame.id = static_cast<std::uint16_t>(m.id);
  return true;
}

Message parse_frame(Message m, const std::vector<std::string_view>& w) {
  if (w.size() < 3) return malformed(std::move(m), "frame needs ID SEC.USEC [DATA]");
  if (!parse_id(w[1], m)) return malformed(std::move(m), "frame: bad identifier '" + std::string(w[1]) + "'");
  const auto [end, ec] = std::from_chars(w[2].data(), w[2].data() + w[2].size(), m.time_s, std::chars_format::fixed);
  if (ec != std::errc{} || end != w[2].data() + w[2].size() || !std::isfinite(m.time_s)) {
    return malformed(std::move(m), "frame: bad time '" + std::string(w[2]) + "'");
  }
  // socketcand writes the data as one run of hex pairs; its protocol document shows them spaced.
  // Take both: one word is a run of pairs, several words are one byte each.
  std::size_t n = 0;
  const auto put = [&](std::string_view byte) {
    if (n >= m.frame.data.size() || !parse_byte(byte, m.frame.data[n])) return false;
    ++n;
    return true;
  };
  if (w.size() == 4) {
    if (w[3].size() % 2 != 0) return malformed(std::move(m), "frame: odd number of hex digits in the data");
    for (std::size_t i = 0; i < w[3].size(); i += 2) {
      if (!put(w[3].substr(i, 2))) return malformed(std::move(m), "frame: bad data '" + std::string(w[3]) + "'");
    }
  } else {
    for (std::size_t i = 3; i < w.size(); ++i) {
      if (!put(w[i])) return malformed(std::move(m), "frame: bad data byte '" + std::string(w[i]) + "'");
    }
  }
  m.frame.len = static_cast<std::uint8_t>(n);
  m.kind = Kind::kFrame;
  return m;
}

Message parse_send(Message m, const std::vector<std::string_view>& w) {
  if (w.size() < 3) return malformed(std::move(m), "send needs ID LEN [B0 ...]");
  if (!parse_id(w[1], m)) return malformed(std::move(m), "send: bad identifier '" + std::string(w[1]) + "'");
  // LEN is decimal for socketcand, hex for python-can: the same digits for 0..8.
  if (w[2].size() != 1 || w[2][0] < '0' || w[2][0] > '8') {
    return malformed(std::move(m), "send: length '" + std::string(w[2]) + "' is not 0..8");
  }
  const auto len = static_cast<std::size_t>(w[2][0] - '0');
  if (w.size() != 3 + len) {
    return malformed(std::move(m), "send: length " + std::to_string(len) + " but " + std::to_string(w.size() - 3) +
                                       " data bytes");
  }
  for (std::size_t i = 0; i < len; ++i) {
    if (!parse_byte(w[3 + i], m.frame.data[i])) {
      return malformed(std::move(m), "send: bad data byte '" + std::string(w[3 + i]) + "'");
    }
  }
  m.frame.len = static_cast<std::uint8_t>(len);
  m.kind = Kind::kSend;
  return m;
}

}  // namespace

bool valid_bus_name(std::string_view bus) {
  if (bus.empty() || bus.size() > 16) return false;
  for (const char c : bus) {
    if (is_space(c) || c == '<' || c == '>' || static_cast<unsigned char>(c) < 0x21 || static_cast<unsigned char>(c) > 0x7E) {
      return false;
    }
  }
  return true;
}

Message parse_message(std::string_view raw) {
  Message m;
  m.raw = std::string(raw);
  if (raw.size() < 2 || raw.front() != '<' || raw.back() != '>') return malformed(std::move(m), "not a < … > message");
  const std::string_view body = raw.substr(1, raw.size() - 2);
  const auto w = split_words(body);
  if (w.empty()) return malformed(std::move(m), "empty message");
  m.word = std::string(w[0]);
  const std::string_view word = w[0];
  if (word == "hi") {
    m.kind = Kind::kHi;
  } else if (word == "ok") {
    m.kind = Kind::kOk;
  } else if (word == "echo") {
    m.kind = Kind::kEcho;
  } else if (word == "rawmode") {
    m.kind = Kind::kRawMode;
  } else if (word == "bcmmode") {
    m.kind = Kind::kBcmMode;
  } else if (word == "error") {
    // Everything after the word, as sent: a refusal's wording or an error frame's class and time.
    std::string_view rest = body.substr(static_cast<std::size_t>(word.data() - body.data()) + word.size());
    while (!rest.empty() && is_space(rest.front())) rest.remove_prefix(1);
    while (!rest.empty() && is_space(rest.back())) rest.remove_suffix(1);
    m.text = std::string(rest);
    m.kind = Kind::kError;
  } else if (word == "open") {
    if (w.size() != 2 || !valid_bus_name(w[1])) return malformed(std::move(m), "open needs one bus name of 1..16 characters");
    m.bus = std::string(w[1]);
    m.kind = Kind::kOpen;
  } else if (word == "frame") {
    return parse_frame(std::move(m), w);
  } else if (word == "send") {
    return parse_send(std::move(m), w);
  } else {
    m.kind = Kind::kUnknown;
  }
  return m;
}

std::string printable(std::string_view bytes, std::size_t max) {
  std::string out;
  for (const char c : bytes) {
    if (out.size() >= max) {
      out += "…";
      break;
    }
    const auto u = static_cast<unsigned char>(c);
    out += (u >= 0x20 && u < 0x7F) ? c : '?';
  }
  return out;
}

void StreamParser::feed(std::string_view chunk) {
  for (const char c : chunk) {
    switch (state_) {
      case State::kOutside:
        if (c == '<') {
          current_.assign(1, '<');
          state_ = State::kInside;
        } else if (!is_space(c)) {
          ++garbage_bytes_;
        }
        break;
      case State::kInside:
        if (c == '<') {  // the open message was cut short: drop it, start over
          garbage_bytes_ += current_.size();
          current_.assign(1, '<');
        } else if (c == '>') {
          current_ += '>';
          ready_.push_back(std::move(current_));
          current_.clear();
          state_ = State::kOutside;
        } else if (current_.size() + 2 > max_message_) {  // with this byte and a closing `>`
          ++oversized_;
          current_.clear();
          current_.shrink_to_fit();
          state_ = State::kSkipping;
        } else {
          current_ += c;
        }
        break;
      case State::kSkipping:
        if (c == '<') {
          current_.assign(1, '<');
          state_ = State::kInside;
        }
        break;
    }
  }
}

bool StreamParser::next(Message& out) {
  if (ready_.empty()) return false;
  out = parse_message(ready_.front());
  ready_.pop_front();
  return true;
}

std::string format_open(std::string_view bus) { return "< open " + std::string(bus) + " >"; }

std::string format_error(std::string_view text) {
  std::string out = "< error ";
  for (const char c : text) {
    out += c == '<' ? '(' : c == '>' ? ')' : c;
  }
  out += " >";
  return out;
}

std::string format_frame(const can::CanFrame& frame, double time_s) {
  long long sec = 0;
  long usec = 0;
  // A time a long long cannot hold (converting it would be undefined) is written as 0, as a
  // negative or non-finite one is: 1e18 s is past any clock's epoch.
  if (std::isfinite(time_s) && time_s > 0.0 && time_s < 1e18) {
    const double whole = std::floor(time_s);
    sec = static_cast<long long>(whole);
    usec = std::lround((time_s - whole) * 1e6);
    if (usec >= 1000000) {  // 0.9999996 s rounds up into the next second
      ++sec;
      usec -= 1000000;
    }
  }
  char head[64];
  std::snprintf(head, sizeof head, "< frame %03X %lld.%06ld ", static_cast<unsigned>(frame.id & can::kMaxStandardId), sec,
                usec);
  std::string out = head;
  static constexpr char kHex[] = "0123456789ABCDEF";
  const std::size_t len = frame.len <= 8 ? frame.len : 8;
  for (std::size_t i = 0; i < len; ++i) {
    out += kHex[frame.data[i] >> 4];
    out += kHex[frame.data[i] & 0x0F];
  }
  out += " >";
  return out;
}

std::string format_send(const can::CanFrame& frame) {
  char head[32];
  const unsigned len = frame.len <= 8 ? frame.len : 8;
  std::snprintf(head, sizeof head, "< send %03X %u ", static_cast<unsigned>(frame.id & can::kMaxStandardId), len);
  std::string out = head;
  for (std::size_t i = 0; i < len; ++i) {
    char byte[4];
    std::snprintf(byte, sizeof byte, "%02X ", static_cast<unsigned>(frame.data[i]));
    out += byte;
  }
  out += ">";
  return out;
}

}  // namespace comanip::host_can::socketcand
