// The socketcand protocol's parser and formatter (host_tools/can/transport/socketcand_protocol.hpp)
// against messages written out by hand from socketcand's doc/protocol.md and state_raw.c, and
// python-can 4.1's socketcand client (what each side writes).
#include "host_tools/can/transport/socketcand_protocol.hpp"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace sc = comanip::host_can::socketcand;
using comanip::can::CanFrame;

namespace {

std::vector<sc::Message> all(sc::StreamParser& p) {
  std::vector<sc::Message> out;
  sc::Message m;
  while (p.next(m)) out.push_back(m);
  return out;
}

CanFrame frame(std::uint16_t id, std::initializer_list<std::uint8_t> bytes) {
  CanFrame f;
  f.id = id;
  for (const auto b : bytes) f.data[f.len++] = b;
  return f;
}

}  // namespace

TEST(SocketcandParse, HandshakeWords) {
  EXPECT_EQ(sc::parse_message("< hi >").kind, sc::Kind::kHi);
  EXPECT_EQ(sc::parse_message("< ok >").kind, sc::Kind::kOk);
  EXPECT_EQ(sc::parse_message("<ok>").kind, sc::Kind::kOk);
  EXPECT_EQ(sc::parse_message("< echo >").kind, sc::Kind::kEcho);
  EXPECT_EQ(sc::parse_message("< rawmode >").kind, sc::Kind::kRawMode);
  EXPECT_EQ(sc::parse_message("< bcmmode >").kind, sc::Kind::kBcmMode);
  const auto open = sc::parse_message("< open vcan0 >");
  EXPECT_EQ(open.kind, sc::Kind::kOpen);
  EXPECT_EQ(open.bus, "vcan0");
  EXPECT_EQ(sc::parse_message("< open >").kind, sc::Kind::kMalformed);
  EXPECT_EQ(sc::parse_message("< open a b >").kind, sc::Kind::kMalformed);
  EXPECT_EQ(sc::parse_message("< open 12345678901234567 >").kind, sc::Kind::kMalformed);  // 17 > 16
  const auto err = sc::parse_message("< error could not open bus >");
  EXPECT_EQ(err.kind, sc::Kind::kError);
  EXPECT_EQ(err.text, "could not open bus");
  // socketcand's error frame: class and time.
  EXPECT_EQ(sc::parse_message("< error 004 12.000001 >").text, "004 12.000001");
  const auto other = sc::parse_message("< rtr 123 23.424242 4 >");
  EXPECT_EQ(other.kind, sc::Kind::kUnknown);
  EXPECT_EQ(other.word, "rtr");
  EXPECT_EQ(sc::parse_message("<  >").kind, sc::Kind::kMalformed);
  EXPECT_EQ(sc::parse_message("hi").kind, sc::Kind::kMalformed);
}

TEST(SocketcandParse, FrameAsSocketcandWritesIt) {
  // state_raw.c: "< frame %03X %ld.%06ld " then "%02X" per byte then " >".
  const auto m = sc::parse_message("< frame 123 23.424242 11223344 >");
  ASSERT_EQ(m.kind, sc::Kind::kFrame);
  EXPECT_FALSE(m.extended);
  EXPECT_EQ(m.frame.id, 0x123);
  EXPECT_EQ(m.frame.len, 4);
  EXPECT_EQ(m.frame.data[0], 0x11);
  EXPECT_EQ(m.frame.data[3], 0x44);
  EXPECT_DOUBLE_EQ(m.time_s, 23.424242);
  // No data: two spaces before '>'.
  const auto empty = sc::parse_message("< frame 7FF 0.000000  >");
  ASSERT_EQ(empty.kind, sc::Kind::kFrame);
  EXPECT_EQ(empty.frame.id, 0x7FF);
  EXPECT_EQ(empty.frame.len, 0);
  // protocol.md's example spaces the bytes; lower case hex too.
  const auto spaced = sc::parse_message("< frame 0a1 1.5 11 22 ab cd >");
  ASSERT_EQ(spaced.kind, sc::Kind::kFrame);
  EXPECT_EQ(spaced.frame.id, 0x0A1);
  EXPECT_EQ(spaced.frame.len, 4);
  EXPECT_EQ(spaced.frame.data[2], 0xAB);
  EXPECT_EQ(sc::parse_message("< frame 123 1.0 aaBBccDDeeFF0011 >").frame.data[7], 0x11);
}

TEST(SocketcandParse, FrameIdentifiersAndErrors) {
  const auto ext = sc::parse_message("< frame 00000123 1.000000 11 >");  // 8 digits: extended
  ASSERT_EQ(ext.kind, sc::Kind::kFrame);
  EXPECT_TRUE(ext.extended);
  EXPECT_EQ(ext.id, 0x123u);
  EXPECT_TRUE(sc::parse_message("< frame 800 1.0 >").extended);  // over 11 bits
  EXPECT_EQ(sc::parse_message("< frame 1.0 >").kind, sc::Kind::kMalformed);
  EXPECT_EQ(sc::parse_message("< frame 12G 1.0 11 >").kind, sc::Kind::kMalformed);
  EXPECT_EQ(sc::parse_message("< frame 123 x 11 >").kind, sc::Kind::kMalformed);
  EXPECT_EQ(sc::parse_message("< frame 123 1.0 112 >").kind, sc::Kind::kMalformed);                // odd digits
  EXPECT_EQ(sc::parse_message("< frame 123 1.0 112233445566778899 >").kind, sc::Kind::kMalformed);  // 9 bytes
  EXPECT_EQ(sc::parse_message("< frame 123 1.0 1 2 3 4 5 6 7 8 9 >").kind, sc::Kind::kMalformed);
  EXPECT_EQ(sc::parse_message("< frame -12 1.0 >").kind, sc::Kind::kMalformed);
  EXPECT_EQ(sc::parse_message("< frame 123 inf >").kind, sc::Kind::kMalformed);
  EXPECT_EQ(sc::parse_message("< frame 200000000 1.0 >").kind, sc::Kind::kMalformed);  // over 29 bits
}

TEST(SocketcandParse, SendAsClientsWriteIt) {
  // python-can 4.1: f"< send {id:X} {len:X} {' '.join(f'{b:x}')} >": single-digit lower-case bytes.
  const auto py = sc::parse_message("< send 123 3 1 ff a >");
  ASSERT_EQ(py.kind, sc::Kind::kSend);
  EXPECT_EQ(py.frame.id, 0x123);
  EXPECT_EQ(py.frame.len, 3);
  EXPECT_EQ(py.frame.data[0], 0x01);
  EXPECT_EQ(py.frame.data[1], 0xFF);
  EXPECT_EQ(py.frame.data[2], 0x0A);
  // python-can with no data: two spaces.
  const auto none = sc::parse_message("< send 41 0  >");
  ASSERT_EQ(none.kind, sc::Kind::kSend);
  EXPECT_EQ(none.frame.id, 0x041);
  EXPECT_EQ(none.frame.len, 0);
  // protocol.md: "< send 1AAAAAAA 2 1 F1 >" is an extended frame.
  const auto ext = sc::parse_message("< send 1AAAAAAA 2 1 F1 >");
  ASSERT_EQ(ext.kind, sc::Kind::kSend);
  EXPECT_TRUE(ext.extended);
  EXPECT_EQ(ext.id, 0x1AAAAAAAu);
  EXPECT_EQ(sc::parse_message("< send 123 2 11 >").kind, sc::Kind::kMalformed);        // fewer bytes than LEN
  EXPECT_EQ(sc::parse_message("< send 123 1 11 22 >").kind, sc::Kind::kMalformed);     // more
  EXPECT_EQ(sc::parse_message("< send 123 9 1 2 3 4 5 6 7 8 9 >").kind, sc::Kind::kMalformed);
  EXPECT_EQ(sc::parse_message("< send 123 1 123 >").kind, sc::Kind::kMalformed);       // 3-digit byte
  EXPECT_EQ(sc::parse_message("< send 123 >").kind, sc::Kind::kMalformed);
  EXPECT_EQ(sc::parse_message("< send xyz 0 >").kind, sc::Kind::kMalformed);
  EXPECT_NE(sc::parse_message("< send 123 2 11 >").text.find("length 2"), std::string::npos);
}

TEST(SocketcandFormat, WritesWhatSocketcandWrites) {
  EXPECT_EQ(sc::format_frame(frame(0x123, {0x11, 0x22, 0xAB}), 23.424242), "< frame 123 23.424242 1122AB >");
  EXPECT_EQ(sc::format_frame(frame(0x001, {}), 0.0), "< frame 001 0.000000  >");
  EXPECT_EQ(sc::format_frame(frame(0x7FF, {0}), 1.9999996), "< frame 7FF 2.000000 00 >");  // rounds into the next second
  EXPECT_EQ(sc::format_frame(frame(0x10, {}), -3.0), "< frame 010 0.000000  >");
  // A time past what a long long holds (1e300 s, which the parser takes as a finite number) is
  // written as 0, not converted out of range.
  EXPECT_EQ(sc::format_frame(frame(0x10, {}), 1e300), "< frame 010 0.000000  >");
  EXPECT_EQ(sc::format_frame(frame(0x10, {}), 1e17), "< frame 010 100000000000000000.000000  >");
  EXPECT_EQ(sc::format_send(frame(0x041, {0x01, 0xA0})), "< send 041 2 01 A0 >");
  EXPECT_EQ(sc::format_send(frame(0x045, {})), "< send 045 0 >");
  EXPECT_EQ(sc::format_open("can0"), "< open can0 >");
  EXPECT_EQ(sc::format_error("no <bus> here"), "< error no (bus) here >");
  EXPECT_EQ(sc::kHi, "< hi >");
  EXPECT_EQ(sc::kOk, "< ok >");
}

TEST(SocketcandFormat, RoundTrips) {
  for (const std::uint16_t id : {std::uint16_t{0x000}, std::uint16_t{0x041}, std::uint16_t{0x5A5}, std::uint16_t{0x7FF}}) {
    for (std::uint8_t len = 0; len <= 8; ++len) {
      CanFrame f;
      f.id = id;
      f.len = len;
      for (std::uint8_t i = 0; i < len; ++i) f.data[i] = static_cast<std::uint8_t>((0x11 * i + id) & 0xFF);
      const auto s = sc::parse_message(sc::format_send(f));
      ASSERT_EQ(s.kind, sc::Kind::kSend) << sc::format_send(f);
      EXPECT_EQ(s.frame.id, id);
      EXPECT_EQ(s.frame.len, len);
      EXPECT_EQ(s.frame.data, f.data);
      const auto r = sc::parse_message(sc::format_frame(f, 1234.000567));
      ASSERT_EQ(r.kind, sc::Kind::kFrame) << sc::format_frame(f, 1234.000567);
      EXPECT_EQ(r.frame.len, len);
      EXPECT_EQ(r.frame.data, f.data);
      EXPECT_NEAR(r.time_s, 1234.000567, 1e-9);
    }
  }
}

TEST(SocketcandStream, MessageSplitAcrossReads) {
  sc::StreamParser p;
  const std::string whole = "< frame 123 1.000000 11 >";
  for (const char c : whole) {
    EXPECT_FALSE(p.has_next());
    p.feed(std::string_view(&c, 1));
  }
  const auto got = all(p);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].kind, sc::Kind::kFrame);
  EXPECT_EQ(got[0].raw, whole);
}

TEST(SocketcandStream, SeveralInOneReadAndGarbageBetween) {
  sc::StreamParser p;
  p.feed("< hi >< ok >\r\n junk< frame 1 2.0 AA > xx< ok");
  const auto got = all(p);
  ASSERT_EQ(got.size(), 3u);
  EXPECT_EQ(got[0].kind, sc::Kind::kHi);
  EXPECT_EQ(got[1].kind, sc::Kind::kOk);
  EXPECT_EQ(got[2].kind, sc::Kind::kFrame);
  EXPECT_EQ(p.garbage_bytes(), 6u);  // "junk", "xx"; spaces and line ends are not garbage
  EXPECT_EQ(p.buffered(), 4u);       // "< ok" waits for its '>'
  p.feed(" >");
  const auto rest = all(p);
  ASSERT_EQ(rest.size(), 1u);
  EXPECT_EQ(rest[0].kind, sc::Kind::kOk);
}

TEST(SocketcandStream, CutShortMessageIsDropped) {
  sc::StreamParser p;
  p.feed("< frame 123 1.0 11< frame 124 1.0 22 >");  // the first lost its end
  const auto got = all(p);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].frame.id, 0x124);
  EXPECT_GT(p.garbage_bytes(), 0u);
}

TEST(SocketcandStream, OversizedMessageIsBoundedAndSkipped) {
  sc::StreamParser p(32);
  // A peer that never closes its message: the buffer stops growing at the bound.
  p.feed("<" + std::string(10000, 'x'));
  EXPECT_LE(p.buffered(), 32u);
  EXPECT_EQ(p.oversized(), 1u);
  p.feed(std::string(10000, 'y') + "> < ok >");
  const auto got = all(p);
  ASSERT_EQ(got.size(), 1u);  // the '>' of the oversized one is skipped, the next message parses
  EXPECT_EQ(got[0].kind, sc::Kind::kOk);
  // Exactly at the bound is still a message; one byte over is not.
  sc::StreamParser q(8);
  q.feed("<123456><1234567>< ok >");
  const auto edge = all(q);
  ASSERT_EQ(edge.size(), 2u);
  EXPECT_EQ(edge[0].raw, "<123456>");
  EXPECT_EQ(edge[1].kind, sc::Kind::kOk);
  EXPECT_EQ(q.oversized(), 1u);
}

TEST(SocketcandStream, Printable) {
  EXPECT_EQ(sc::printable("< hi >\n"), "< hi >?");
  EXPECT_EQ(sc::printable(std::string(100, 'a'), 4), "aaaa…");
}
