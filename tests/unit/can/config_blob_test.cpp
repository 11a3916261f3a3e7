// firmware/can/config_blob.hpp: the configuration blob's layout against docs/can-protocol.md
// (lengths and header bytes worked out by hand), the round trip and every decode error.
#include <gtest/gtest.h>

#include <array>
#include <bit>
#include <cmath>
#include <cstring>
#include <string>

#include "firmware/can/config_blob.hpp"
#include "firmware/law/rcm_law.hpp"

namespace comanip::can {
namespace {

using Blob = std::array<std::uint8_t, kConfigBlobLength>;

Blob encoded(const law::RcmConfig& c) {
  Blob b{};
  EXPECT_EQ(encode_config_blob(c, b.data(), b.size()), kConfigBlobLength);
  return b;
}

// Every field's bit pattern equal (the tare's biases excepted, as the blob carries none).
void expect_same_loaded(const law::RcmConfig& a, const law::RcmConfig& b) {
  std::vector<std::uint32_t> va, vb;
  law::for_each_config_field(a, [&](const law::ConfigField& f, const auto& v) {
    if (f.role == law::FieldRole::kLoaded) va.push_back(blob_detail::bits_of(v));
  });
  law::for_each_config_field(b, [&](const law::ConfigField& f, const auto& v) {
    if (f.role == law::FieldRole::kLoaded) vb.push_back(blob_detail::bits_of(v));
  });
  EXPECT_EQ(va, vb);
}

// The offset of a loaded field in the blob, and its index.
std::pair<std::size_t, std::uint16_t> where(const std::string& wanted) {
  std::size_t at = kConfigBlobHeaderBytes;
  std::uint16_t index = 0;
  std::pair<std::size_t, std::uint16_t> found{0, kNoField};
  law::RcmConfig c{};
  law::for_each_config_field(c, [&](const law::ConfigField& f, const auto& v) {
    if (f.role != law::FieldRole::kLoaded) return;
    char name[96];
    law::format_field_name(f, name);
    if (wanted == name) found = {at, index};
    at += sizeof(v);
    ++index;
  });
  return found;
}

TEST(ConfigBlob, LengthAndHeaderByHand) {
  // 12 header bytes; 2 rates; the arm's 47 floats; per sensor 36 + 1 + 1 + 3 floats and 2 u16
  // (its 6 biases are the tare's); per encoder a u8 and a float; per motor 7 floats; 4 floats.
  EXPECT_EQ(kConfigBlobLength, 12u + 2u * 4u + 47u * 4u + 2u * (41u * 4u + 2u * 2u) + 4u * (1u + 4u) + 4u * 7u * 4u +
                                   4u * 4u);
  EXPECT_EQ(kConfigBlobLength, 692u);
  EXPECT_EQ(config_field_count(), 2u + 47u + 2u * 43u + 4u * 2u + 4u * 7u + 4u);  // 175
  const Blob b = encoded(law::reference_rcm_params().config);
  EXPECT_EQ(b[0], 0x43);  // "CCFG"
  EXPECT_EQ(b[1], 0x43);
  EXPECT_EQ(b[2], 0x46);
  EXPECT_EQ(b[3], 0x47);
  EXPECT_EQ(b[4], 0x01);  // layout version 1
  EXPECT_EQ(b[5], 0x00);
  EXPECT_EQ(b[6], 175u);  // field count 175 = 0x00AF
  EXPECT_EQ(b[7], 0x00);
  const auto u = [&b](std::size_t i) { return static_cast<std::uint32_t>(b[i]); };
  EXPECT_EQ(u(8) | (u(9) << 8) | (u(10) << 16) | (u(11) << 24), kConfigLayoutCrc);
  // control_rate_Hz = 10000 = 0x461C4000, little-endian.
  EXPECT_EQ(b[12], 0x00);
  EXPECT_EQ(b[13], 0x40);
  EXPECT_EQ(b[14], 0x1C);
  EXPECT_EQ(b[15], 0x46);
  // encoders[0].counter_bits is one byte, 32 on the reference arm (TIM2), followed by its scale.
  const auto [bits_at, bits_index] = where("encoders[0].counter_bits");
  EXPECT_EQ(bits_at, 12u + 8u + 47u * 4u + 2u * 168u);
  EXPECT_EQ(b[bits_at], 32u);
  EXPECT_EQ(where("encoders[1].counter_bits").first, bits_at + 5u);
  EXPECT_EQ(b[bits_at + 5u], 16u);
  // sensor1.adc_full_scale_counts: 4095 = FF 0F, after 2 rates, the arm, and 41 floats.
  const std::size_t full_at = where("sensor1.adc_full_scale_counts").first;
  EXPECT_EQ(full_at, 12u + 8u + 188u + 164u);
  EXPECT_EQ(b[full_at], 0xFF);
  EXPECT_EQ(b[full_at + 1], 0x0F);
  EXPECT_EQ(encode_config_blob(law::RcmConfig{}, std::array<std::uint8_t, 691>{}.data(), 691), 0u);
  (void)bits_index;
}

TEST(ConfigBlob, TheFieldListCrcIsPinned) {
  // The field list's CRC-32 is part of the protocol: a tool and a board built from different
  // LawConfig layouts refuse each other. A change here is a layout change: make it deliberately
  // (docs/can-protocol.md, "Configuration load") and update the value.
  EXPECT_EQ(kConfigLayoutCrc, 0x1c701261u);
  // The same from the visitor's names at run time: name, NUL, unit, NUL, type code per field.
  std::string text;
  law::RcmConfig c{};
  law::for_each_config_field(c, [&](const law::ConfigField& f, const auto& v) {
    if (f.role != law::FieldRole::kLoaded) return;
    char name[96];
    law::format_field_name(f, name);
    text += name;
    text += '\0';
    text += f.unit;
    text += '\0';
    text += static_cast<char>(sizeof(v) == 4 ? 1 : sizeof(v) == 2 ? 2 : 3);
  });
  EXPECT_EQ(crc32(reinterpret_cast<const std::uint8_t*>(text.data()), text.size()), kConfigLayoutCrc);
}

TEST(ConfigBlob, RoundTripKeepsEveryFieldAndLeavesTheBiasesAlone) {
  law::RcmConfig c = law::reference_rcm_params().config;
  c.motors[2].torque_constant_NmA = 0.0375f;
  c.sensor2.calibration(4, 1) = -1.25e-3f;
  c.encoders[3].counter_bits = 24;
  c.sensor1.rail_margin_counts = 17;
  c.arm.handle_to_tip_m = 0.2625f;
  const Blob b = encoded(c);
  law::RcmConfig out{};
  out.sensor1.bias_V = sensing::Vec6f::Constant(1.5f);
  const BlobDecode d = decode_config_blob(b.data(), b.size(), out);
  ASSERT_FALSE(d) << describe(d.error);
  expect_same_loaded(c, out);
  EXPECT_EQ(out.motors[2].torque_constant_NmA, 0.0375f);
  EXPECT_EQ(out.encoders[3].counter_bits, 24u);
  EXPECT_EQ(out.sensor1.bias_V, sensing::Vec6f::Constant(1.5f));  // the tare's, untouched
  // Negative zero and subnormals pass as bit patterns.
  c.arm.gravity_mps2(0) = -0.0f;
  c.motors[0].rotor_inertia_kgm2 = 1e-40f;
  const Blob b2 = encoded(c);
  ASSERT_FALSE(decode_config_blob(b2.data(), b2.size(), out));
  EXPECT_TRUE(std::signbit(out.arm.gravity_mps2(0)));
  EXPECT_EQ(out.motors[0].rotor_inertia_kgm2, 1e-40f);
}

TEST(ConfigBlob, EveryDecodeErrorIsNamed) {
  const law::RcmConfig ref = law::reference_rcm_params().config;
  const Blob good = encoded(ref);
  law::RcmConfig before{};
  before.control_rate_Hz = 5000.0f;
  const auto decode = [&](const std::uint8_t* p, std::size_t n) {
    law::RcmConfig out = before;
    const BlobDecode d = decode_config_blob(p, n, out);
    // A header error writes nothing (a field error may have written the fields before it).
    if (d.error != BlobError::kNotFinite) expect_same_loaded(out, before);
    return d;
  };
  EXPECT_EQ(decode(good.data(), good.size() - 1).error, BlobError::kWrongLength);
  Blob b = good;
  b[0] = 'X';
  EXPECT_EQ(decode(b.data(), b.size()).error, BlobError::kBadMagic);
  b = good;
  b[4] = 2;
  EXPECT_EQ(decode(b.data(), b.size()).error, BlobError::kWrongLayoutVersion);
  b = good;
  b[6] = 174;
  EXPECT_EQ(decode(b.data(), b.size()).error, BlobError::kWrongFieldCount);
  b = good;
  b[9] ^= 0x01;
  EXPECT_EQ(decode(b.data(), b.size()).error, BlobError::kWrongLayoutCrc);
  // A NaN or an Inf anywhere names the field.
  for (const char* name : {"motors[2].torque_constant_NmA", "control_rate_Hz", "duty_limit", "sensor2.calibration[5][5]"}) {
    const auto [at, index] = where(name);
    ASSERT_NE(index, kNoField) << name;
    for (const float bad : {std::nanf(""), INFINITY, -INFINITY}) {
      b = good;
      const std::uint32_t bits = std::bit_cast<std::uint32_t>(bad);
      for (std::size_t i = 0; i < 4; ++i) b[at + i] = static_cast<std::uint8_t>(bits >> (8 * i));
      const BlobDecode d = decode(b.data(), b.size());
      EXPECT_EQ(d.error, BlobError::kNotFinite) << name;
      EXPECT_EQ(d.field, index) << name;
    }
  }
  EXPECT_EQ(reason_of(BlobError::kNotFinite), Reason::kNotFinite);
  EXPECT_EQ(reason_of(BlobError::kWrongLayoutCrc), Reason::kInconsistent);
  EXPECT_EQ(reason_of(BlobError::kBadMagic), Reason::kMalformed);
  EXPECT_EQ(std::string(describe(BlobError::kWrongFieldCount)).find("field count"), 8u);
}

}  // namespace
}  // namespace comanip::can
