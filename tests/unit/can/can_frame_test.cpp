// firmware/can/can_frame.hpp: the identifier layout, little-endian packing, saturating
// quantisation, CRC-32 and the worst-case frame length, against numbers worked out by hand.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>

#include "firmware/can/can_frame.hpp"

using namespace comanip::can;

namespace {
CanFrame blank() {
  CanFrame f{};
  f.len = 8;
  return f;
}
}  // namespace

TEST(CanId, NodeInTheTopFiveBitsTypeInTheLowSix) {
  // node 5 = 0b00101, type 4 = 0b000100: 0b00101'000100 = 0x144.
  EXPECT_EQ(make_id(5, 4), 0x144);
  EXPECT_EQ(node_of(0x144), 5);
  EXPECT_EQ(type_of(0x144), 4);
  // The corners: the broadcast node with type 1 is 0x001; node 31 type 63 is 0x7FF.
  EXPECT_EQ(make_id(kBroadcastNode, 1), 0x001);
  EXPECT_EQ(make_id(31, 63), 0x7FF);
  EXPECT_EQ(kNodeMask, 0x7C0);
  // Out-of-range fields are masked, never spill into the other field or past 11 bits.
  EXPECT_EQ(make_id(32, 4), 0x004);
  EXPECT_EQ(make_id(1, 64), 0x040);
}

TEST(CanPacking, UnsignedLittleEndian) {
  CanFrame f = blank();
  put_u16(f, 0, 0x1234);     // bytes 0..1
  put_u24(f, 2, 0xABCDEF);   // bytes 2..4
  put_u8(f, 5, 0x77);
  const std::uint8_t want[8] = {0x34, 0x12, 0xEF, 0xCD, 0xAB, 0x77, 0x00, 0x00};
  for (std::size_t i = 0; i < 8; ++i) EXPECT_EQ(f.data[i], want[i]) << "byte " << i;
  EXPECT_EQ(get_u16(f, 0), 0x1234);
  EXPECT_EQ(get_u24(f, 2), 0xABCDEFu);
  EXPECT_EQ(get_u8(f, 5), 0x77);
  CanFrame w = blank();
  put_u32(w, 4, 0xDEADBEEF);  // bytes 4..7
  EXPECT_EQ(w.data[4], 0xEF);
  EXPECT_EQ(w.data[5], 0xBE);
  EXPECT_EQ(w.data[6], 0xAD);
  EXPECT_EQ(w.data[7], 0xDE);
  EXPECT_EQ(get_u32(w, 4), 0xDEADBEEFu);
  // put_u24 keeps only the low 24 bits and leaves the next byte alone.
  CanFrame g = blank();
  g.data[3] = 0x5A;
  put_u24(g, 0, 0xFF123456u);
  EXPECT_EQ(g.data[0], 0x56);
  EXPECT_EQ(g.data[2], 0x12);
  EXPECT_EQ(g.data[3], 0x5A);
}

TEST(CanPacking, SignedTwosComplement) {
  CanFrame f = blank();
  put_i16(f, 0, -2);        // 0xFFFE
  put_i24(f, 2, -1500000);  // 2^24 − 1 500 000 = 15 277 216 = 0xE91CA0
  put_i8(f, 5, -25);        // 0xE7
  EXPECT_EQ(f.data[0], 0xFE);
  EXPECT_EQ(f.data[1], 0xFF);
  EXPECT_EQ(f.data[2], 0xA0);
  EXPECT_EQ(f.data[3], 0x1C);
  EXPECT_EQ(f.data[4], 0xE9);
  EXPECT_EQ(f.data[5], 0xE7);
  EXPECT_EQ(get_i16(f, 0), -2);
  EXPECT_EQ(get_i24(f, 2), -1500000);
  EXPECT_EQ(get_i8(f, 5), -25);
  // 24-bit extremes: 0x800000 is −2^23, 0x7FFFFF is 2^23 − 1.
  CanFrame g = blank();
  g.data[0] = 0x00;
  g.data[1] = 0x00;
  g.data[2] = 0x80;
  EXPECT_EQ(get_i24(g, 0), -8388608);
  g.data[0] = 0xFF;
  g.data[1] = 0xFF;
  g.data[2] = 0x7F;
  EXPECT_EQ(get_i24(g, 0), 8388607);
}

TEST(CanPacking, Float32IsTheIeeeBitPatternLittleEndian) {
  CanFrame f = blank();
  put_f32(f, 0, 1.0f);    // 0x3F800000
  put_f32(f, 4, -2.5f);   // sign 1, exponent 128, mantissa 0.25: 0xC0200000
  const std::uint8_t want[8] = {0x00, 0x00, 0x80, 0x3F, 0x00, 0x00, 0x20, 0xC0};
  for (std::size_t i = 0; i < 8; ++i) EXPECT_EQ(f.data[i], want[i]) << "byte " << i;
  put_f32(f, 0, 0.1f);  // 0x3DCCCCCD
  EXPECT_EQ(f.data[0], 0xCD);
  EXPECT_EQ(f.data[3], 0x3D);
  EXPECT_EQ(get_f32(f, 0), 0.1f);
  EXPECT_EQ(get_f32(f, 4), -2.5f);
  put_f32(f, 0, std::numeric_limits<float>::quiet_NaN());
  EXPECT_TRUE(std::isnan(get_f32(f, 0)));
}

TEST(CanQuantise, RoundsHalfAwayFromZero) {
  EXPECT_EQ(quantise_signed<16>(0.25f, 1000.0f), 250);
  // 7.3125 = 117/16 is exact in binary: × 1000 = 7312.5 exactly, rounded away from zero.
  EXPECT_EQ(quantise_signed<16>(7.3125f, 1000.0f), 7313);
  EXPECT_EQ(quantise_signed<16>(-7.3125f, 1000.0f), -7313);
  // The largest float below 1/2 stays 0 (x + 0.5f would round it up to 1).
  EXPECT_EQ(round_half_away(0.49999997f), 0);
  EXPECT_EQ(round_half_away(-0.49999997f), 0);
  EXPECT_EQ(quantise_unsigned<16>(0.5f, 50000.0f), 25000u);
  EXPECT_EQ(quantise_unsigned<16>(1.0f, 50000.0f), 50000u);
}

TEST(CanQuantise, SaturatesAndReservesTheLowestCodeForNaN) {
  const float inf = std::numeric_limits<float>::infinity();
  const float nan = std::numeric_limits<float>::quiet_NaN();
  EXPECT_EQ(quantise_signed<16>(40.0f, 1000.0f), 32767);
  EXPECT_EQ(quantise_signed<16>(-40.0f, 1000.0f), -32767);
  EXPECT_EQ(quantise_signed<16>(inf, 1000.0f), 32767);
  EXPECT_EQ(quantise_signed<16>(-inf, 1000.0f), -32767);
  EXPECT_EQ(quantise_signed<16>(nan, 1000.0f), -32768);
  EXPECT_EQ(quantise_signed<24>(9.0f, 1.0e6f), 8388607);
  EXPECT_EQ(quantise_signed<24>(nan, 1.0e6f), -8388608);
  EXPECT_EQ(quantise_signed<8>(-2.0f, 100.0f), -127);
  EXPECT_TRUE(std::isnan(dequantise_signed<16>(-32768, 1000.0f)));
  EXPECT_FLOAT_EQ(dequantise_signed<16>(-32767, 1000.0f), -32.767f);
  EXPECT_EQ(quantise_unsigned<16>(2.0f, 50000.0f), 65535u);  // 100 000 > 65 535
  EXPECT_EQ(quantise_unsigned<16>(-1.0f, 50000.0f), 0u);
  EXPECT_EQ(quantise_unsigned<16>(nan, 50000.0f), 0u);
}

TEST(CanCrc32, MatchesTheStandardCheckValue) {
  // CRC-32/ISO-HDLC (zlib's crc32) of "123456789" is 0xCBF43926.
  const std::uint8_t digits[9] = {'1', '2', '3', '4', '5', '6', '7', '8', '9'};
  EXPECT_EQ(crc32(digits, 9), 0xCBF43926u);
  EXPECT_EQ(crc32_update(crc32(digits, 4), digits + 4, 5), 0xCBF43926u);  // in two pieces
  EXPECT_EQ(crc32(digits, 0), 0u);
}

TEST(CanFrameBits, WorstCaseStuffingByHand) {
  // 8 bytes: 34 + 64 = 98 stuffable bits, ⌊97/4⌋ = 24 stuff bits, + 13 fixed = 135.
  EXPECT_EQ(frame_bits_worst_case(8), 135u);
  // 0 bytes: 34 + ⌊33/4⌋ = 8 + 13 = 55.   1 byte: 42 + ⌊41/4⌋ = 10 + 13 = 65.
  EXPECT_EQ(frame_bits_worst_case(0), 55u);
  EXPECT_EQ(frame_bits_worst_case(1), 65u);
  // 2 bytes: 50 + ⌊49/4⌋ = 12 + 13 = 75.
  EXPECT_EQ(frame_bits_worst_case(2), 75u);
  // At 1 Mbit/s, 8-byte frames back to back: 10^6 / 135 = 7407 a second (docs/can-protocol.md budgets the telemetry on 7–8 k).
  EXPECT_EQ(kBitRate / frame_bits_worst_case(8), 7407u);
}
