#pragma once
// The CAN frame of the comanip protocol (docs/can-protocol.md) and the byte-level tools every
// message's codec is written with: the 11-bit identifier layout, little-endian packing written out
// byte by byte (no memcpy of structs, no type punning: floats go through std::bit_cast), saturating
// quantisation of physical values to scaled integers, CRC-32, and the worst-case length of a frame
// on the wire (for the bus-load budget).
//
// Shared by the board and host_tools: no heap, no exceptions, no virtual calls, nothing here
// depends on a driver. The bxCAN driver has its own frame type (drivers/stm32f4/bxcan.hpp); the
// board's glue copies id, length and data between the two.
#include <array>
#include <bit>
#include <cstdint>

namespace comanip::can {

// A classic CAN 2.0A data frame: 11-bit identifier, 0..8 data bytes.
struct CanFrame {
  std::uint16_t id = 0;
  std::uint8_t len = 0;
  std::array<std::uint8_t, 8> data{};
};

// ---- identifier: node (5 bits) | message type (6 bits), ODrive CAN Simple style ---------------
// id = node << 6 | type. Node 0 is the broadcast address (host to every board); boards take 1..31.
// Lower identifiers win arbitration: broadcast frames first, then node by node, and within a node
// the lower message types (commands) before the higher ones (telemetry).
inline constexpr int kNodeBits = 5;
inline constexpr int kTypeBits = 6;
inline constexpr std::uint8_t kBroadcastNode = 0;
inline constexpr std::uint8_t kMaxNode = (1u << kNodeBits) - 1u;        // 31
inline constexpr std::uint16_t kTypeMask = (1u << kTypeBits) - 1u;      // 0x03F
inline constexpr std::uint16_t kNodeMask = kMaxNode << kTypeBits;       // 0x7C0, a bxCAN filter mask
inline constexpr std::uint16_t kMaxStandardId = 0x7FF;

constexpr std::uint16_t make_id(std::uint8_t node, std::uint8_t type) {
  return static_cast<std::uint16_t>(((node & kMaxNode) << kTypeBits) | (type & kTypeMask));
}
constexpr std::uint8_t node_of(std::uint16_t id) {
  return static_cast<std::uint8_t>((id >> kTypeBits) & kMaxNode);
}
constexpr std::uint8_t type_of(std::uint16_t id) { return static_cast<std::uint8_t>(id & kTypeMask); }

// ---- little-endian packing, written out -------------------------------------------------------
// `at` is the first byte; callers keep at + width ≤ 8 (every message's layout is fixed).
constexpr void put_u8(CanFrame& f, std::size_t at, std::uint8_t v) { f.data[at] = v; }
constexpr void put_u16(CanFrame& f, std::size_t at, std::uint16_t v) {
  f.data[at] = static_cast<std::uint8_t>(v & 0xFFu);
  f.data[at + 1] = static_cast<std::uint8_t>(v >> 8);
}
// The low 24 bits of v.
constexpr void put_u24(CanFrame& f, std::size_t at, std::uint32_t v) {
  f.data[at] = static_cast<std::uint8_t>(v & 0xFFu);
  f.data[at + 1] = static_cast<std::uint8_t>((v >> 8) & 0xFFu);
  f.data[at + 2] = static_cast<std::uint8_t>((v >> 16) & 0xFFu);
}
constexpr void put_u32(CanFrame& f, std::size_t at, std::uint32_t v) {
  f.data[at] = static_cast<std::uint8_t>(v & 0xFFu);
  f.data[at + 1] = static_cast<std::uint8_t>((v >> 8) & 0xFFu);
  f.data[at + 2] = static_cast<std::uint8_t>((v >> 16) & 0xFFu);
  f.data[at + 3] = static_cast<std::uint8_t>(v >> 24);
}
// Two's complement through the unsigned type: well defined for every value (C++20).
constexpr void put_i8(CanFrame& f, std::size_t at, std::int8_t v) { put_u8(f, at, static_cast<std::uint8_t>(v)); }
constexpr void put_i16(CanFrame& f, std::size_t at, std::int16_t v) { put_u16(f, at, static_cast<std::uint16_t>(v)); }
constexpr void put_i24(CanFrame& f, std::size_t at, std::int32_t v) { put_u24(f, at, static_cast<std::uint32_t>(v)); }
// IEEE 754 binary32, little-endian (the bit pattern, whatever the host's byte order).
constexpr void put_f32(CanFrame& f, std::size_t at, float v) { put_u32(f, at, std::bit_cast<std::uint32_t>(v)); }

constexpr std::uint8_t get_u8(const CanFrame& f, std::size_t at) { return f.data[at]; }
constexpr std::uint16_t get_u16(const CanFrame& f, std::size_t at) {
  return static_cast<std::uint16_t>(f.data[at] | (f.data[at + 1] << 8));
}
constexpr std::uint32_t get_u24(const CanFrame& f, std::size_t at) {
  return static_cast<std::uint32_t>(f.data[at]) | (static_cast<std::uint32_t>(f.data[at + 1]) << 8) |
         (static_cast<std::uint32_t>(f.data[at + 2]) << 16);
}
constexpr std::uint32_t get_u32(const CanFrame& f, std::size_t at) {
  return static_cast<std::uint32_t>(f.data[at]) | (static_cast<std::uint32_t>(f.data[at + 1]) << 8) |
         (static_cast<std::uint32_t>(f.data[at + 2]) << 16) | (static_cast<std::uint32_t>(f.data[at + 3]) << 24);
}
constexpr std::int8_t get_i8(const CanFrame& f, std::size_t at) { return static_cast<std::int8_t>(get_u8(f, at)); }
constexpr std::int16_t get_i16(const CanFrame& f, std::size_t at) { return static_cast<std::int16_t>(get_u16(f, at)); }
// Sign-extends bit 23.
constexpr std::int32_t get_i24(const CanFrame& f, std::size_t at) {
  const std::uint32_t u = get_u24(f, at);
  return (u & 0x800000u) != 0u ? static_cast<std::int32_t>(u | 0xFF000000u) : static_cast<std::int32_t>(u);
}
constexpr float get_f32(const CanFrame& f, std::size_t at) { return std::bit_cast<float>(get_u32(f, at)); }

// ---- saturating quantisation ------------------------------------------------------------------
// A physical value v goes on the wire as round(v · counts_per_unit), rounded half away from zero
// and saturated to ±(2^(bits−1) − 1). The most negative code −2^(bits−1) is reserved: it carries a
// NaN (a DBC decoder shows it as the range's lower end; docs/can-protocol.md says so). Every
// float-to-integer conversion here happens on a value already clamped into range (no UB).
// |x| < 2^24: truncate, then compare the (exact) remainder with 1/2 — x + 0.5f would round
// 0.49999997 up to 1 in float arithmetic.
constexpr std::int32_t round_half_away(float x) {
  const auto t = static_cast<std::int32_t>(x);
  const float frac = x - static_cast<float>(t);
  if (frac >= 0.5f) return t + 1;
  if (frac <= -0.5f) return t - 1;
  return t;
}
template <int bits>
constexpr std::int32_t quantise_signed(float v, float counts_per_unit) {
  static_assert(bits >= 2 && bits <= 24, "a float carries 24 significant bits");
  constexpr std::int32_t kMax = (std::int32_t{1} << (bits - 1)) - 1;
  constexpr std::int32_t kNaN = -kMax - 1;
  if (v != v) return kNaN;
  const float x = v * counts_per_unit;
  if (!(x < static_cast<float>(kMax))) return kMax;  // also +Inf
  if (!(x > static_cast<float>(-kMax))) return -kMax;
  return round_half_away(x);
}
template <int bits>
constexpr float dequantise_signed(std::int32_t raw, float counts_per_unit) {
  constexpr std::int32_t kNaN = -(std::int32_t{1} << (bits - 1));
  if (raw == kNaN) return std::bit_cast<float>(0x7FC00000u);  // quiet NaN
  return static_cast<float>(raw) / counts_per_unit;
}
// Unsigned: saturated to [0, 2^bits − 1]; a NaN goes on as 0 (these fields carry no NaN code).
template <int bits>
constexpr std::uint32_t quantise_unsigned(float v, float counts_per_unit) {
  static_assert(bits >= 1 && bits <= 24, "a float carries 24 significant bits");
  constexpr std::uint32_t kMax = (std::uint32_t{1} << bits) - 1u;
  const float x = v * counts_per_unit;
  if (!(x > 0.0f)) return 0u;  // also NaN
  if (!(x < static_cast<float>(kMax))) return kMax;
  return static_cast<std::uint32_t>(round_half_away(x));
}
constexpr float dequantise_unsigned(std::uint32_t raw, float counts_per_unit) {
  return static_cast<float>(raw) / counts_per_unit;
}

// ---- CRC-32 (IEEE 802.3 / zlib: reflected polynomial 0xEDB88320, init and final xor all ones) --
// Bitwise, no table: it runs over a parameter table or a configuration blob, not per frame.
constexpr std::uint32_t crc32_update(std::uint32_t crc, const std::uint8_t* bytes, std::size_t n) {
  crc = ~crc;
  for (std::size_t i = 0; i < n; ++i) {
    crc ^= bytes[i];
    for (int b = 0; b < 8; ++b) crc = (crc >> 1) ^ (0xEDB88320u & (0u - (crc & 1u)));
  }
  return ~crc;
}
constexpr std::uint32_t crc32(const std::uint8_t* bytes, std::size_t n) { return crc32_update(0u, bytes, n); }

// ---- a frame on the wire ----------------------------------------------------------------------
// Worst-case bits of a classic data frame with an 11-bit identifier and `len` data bytes, the
// interframe space included (Davis, Burns, Bril, Lukkien 2007, "CAN schedulability analysis:
// refuted, revisited and revised", eq. 2): the 34 + 8·len bits from SOF to the end of the CRC may
// carry one stuff bit per 4 after the first, ⌊(34 + 8·len − 1)/4⌋; 13 more bits (CRC delimiter,
// ACK slot and delimiter, 7 EOF, 3 of interframe space) are never stuffed.
//   len 8: 34 + 64 + 24 + 13 = 135 bits;  len 0: 34 + 8 + 13 = 55 bits.
constexpr std::uint32_t frame_bits_worst_case(std::uint8_t len) {
  const std::uint32_t stuffed = 34u + 8u * len;
  return stuffed + (stuffed - 1u) / 4u + 13u;
}
inline constexpr std::uint32_t kBitRate = 1000000;  // 1 Mbit/s

}  // namespace comanip::can
