// firmware/can/can_transfer.hpp: lost samples from the sequence counter, the configuration blob in
// 6-byte chunks (through the codec and back), the build id from a git commit id.
#include <gtest/gtest.h>

#include <array>
#include <cstdint>

#include "firmware/can/can_frame.hpp"
#include "firmware/can/can_transfer.hpp"

using namespace comanip::can;

TEST(CanTransfer, SamplesLostAcrossTheWrap) {
  EXPECT_EQ(samples_lost(41, 42), 0);
  EXPECT_EQ(samples_lost(41, 45), 3);    // 42, 43, 44
  EXPECT_EQ(samples_lost(254, 1), 2);    // 255, 0
  EXPECT_EQ(samples_lost(255, 0), 0);
  EXPECT_EQ(samples_lost(10, 10), 255);  // a repeat reads as 255 lost: 256 apart
}

TEST(CanTransfer, BlobInChunksAndBack) {
  // 20 bytes: ⌈20/6⌉ = 4 chunks, the last carrying bytes 18, 19 and four zeros.
  std::array<std::uint8_t, 20> blob{};
  for (std::size_t i = 0; i < blob.size(); ++i) blob[i] = static_cast<std::uint8_t>(0xA0 + i);
  EXPECT_EQ(config_chunk_count(20), 4u);
  EXPECT_EQ(config_chunk_count(18), 3u);
  EXPECT_EQ(config_chunk_count(0), 0u);
  const ConfigData last = config_chunk(blob.data(), blob.size(), 3);
  EXPECT_EQ(last.bytes[0], 0xB2);
  EXPECT_EQ(last.bytes[1], 0xB3);
  EXPECT_EQ(last.bytes[2], 0);
  EXPECT_EQ(last.bytes[5], 0);
  // Through the codec: chunk 3 at node 1 is 0x04C, 03 00 B2 B3 00 00 00 00.
  const CanFrame f = encode(1, last);
  EXPECT_EQ(f.id, 0x04C);
  EXPECT_EQ(f.data[0], 0x03);
  EXPECT_EQ(f.data[2], 0xB2);
  EXPECT_EQ(f.data[4], 0x00);
  std::array<std::uint8_t, 20> got{};
  for (std::uint16_t c = 0; c < 4; ++c) {
    ConfigData d{};
    ASSERT_EQ(decode(encode(1, config_chunk(blob.data(), blob.size(), c)), d), DecodeStatus::kOk);
    ASSERT_TRUE(store_config_chunk(d, got.data(), got.size())) << c;
  }
  EXPECT_EQ(got, blob);
  EXPECT_EQ(crc32(got.data(), got.size()), crc32(blob.data(), blob.size()));
  // Past the end, or padding that is not zero: refused, nothing written.
  ConfigData past{};
  past.chunk = 4;
  EXPECT_FALSE(store_config_chunk(past, got.data(), got.size()));
  ConfigData bad = last;
  bad.bytes[3] = 1;
  got[18] = 0;
  EXPECT_FALSE(store_config_chunk(bad, got.data(), got.size()));
  EXPECT_EQ(got[18], 0);
}

TEST(CanTransfer, BuildIdFromTheCommit) {
  EXPECT_EQ(build_id_from_hex("6f91f1b0c2d3"), 0x6F91F1B0u);
  EXPECT_EQ(build_id_from_hex("ABCDEF01"), 0xABCDEF01u);
  EXPECT_EQ(build_id_from_hex("unknown"), 0u);
  EXPECT_EQ(build_id_from_hex("6f91f"), 0u);  // too short
  static_assert(build_id_from_hex("29f1e36a") == 0x29F1E36Au);
}
