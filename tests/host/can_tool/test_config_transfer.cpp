// The configuration transfer against the fake board: begin with length and CRC-32, 6-byte
// chunks, at most 4 unacknowledged, the resend from the chunk the board names, commit.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <sstream>

#include "client_rig.hpp"
#include "fake_board.hpp"
#include "host_tools/can/tool/commands.hpp"
#include "host_tools/can/tool/config_transfer.hpp"

namespace comanip::can_tool {
namespace {

using test::FakeBoard;
using test::FakeClock;

using Rig = test::ClientRig<0>;

std::vector<std::uint8_t> bytes(const std::string& s) { return {s.begin(), s.end()}; }

TEST(CanToolConfig, BeginCarriesLengthAndTheZlibCrc) {
  Rig r;
  r.board.info.config_length = 9;
  ASSERT_TRUE(r.client.connect().ok());
  // CRC-32 (IEEE 802.3, zlib) of "123456789" is the standard check value 0xCBF43926.
  const Status s = load_config(r.client, bytes("123456789"));
  ASSERT_TRUE(s.ok()) << s.message;
  EXPECT_EQ(r.board.loaded, bytes("123456789"));
  std::vector<can::CanFrame> control, data;
  for (const auto& f : r.board.from_host) {
    if (f.id == 0x04B) control.push_back(f);
    if (f.id == 0x04C) data.push_back(f);
  }
  ASSERT_EQ(control.size(), 2u);  // begin, commit
  // begin: op 1, section 0, length 9 = 09 00, CRC 26 39 F4 CB.
  const std::array<std::uint8_t, 8> begin{0x01, 0x00, 0x09, 0x00, 0x26, 0x39, 0xF4, 0xCB};
  for (std::size_t i = 0; i < 8; ++i) EXPECT_EQ(control[0].data[i], begin[i]) << i;
  EXPECT_EQ(control[1].data[0], 0x02);
  // Two chunks: "123456" and "789" padded with zeros.
  ASSERT_EQ(data.size(), 2u);
  const std::array<std::uint8_t, 8> c1{0x01, 0x00, '7', '8', '9', 0, 0, 0};
  for (std::size_t i = 0; i < 8; ++i) EXPECT_EQ(data[1].data[i], c1[i]) << i;
}

TEST(CanToolConfig, ResendsFromTheChunkTheBoardExpects) {
  Rig r;
  r.board.info.config_length = 60;  // 10 chunks
  r.board.lose_chunk_once = 2;      // chunk 2 lost: 3, 4, 5 answered `sequence`, next 2
  ASSERT_TRUE(r.client.connect().ok());
  std::vector<std::uint8_t> blob(60);
  for (std::size_t i = 0; i < blob.size(); ++i) blob[i] = static_cast<std::uint8_t>(i * 7 + 1);
  TransferReport rep;
  const Status s = load_config(r.client, blob, &rep);
  ASSERT_TRUE(s.ok()) << s.message;
  EXPECT_EQ(r.board.loaded, blob);
  EXPECT_EQ(rep.chunks, 10u);
  EXPECT_EQ(rep.rewinds, 1u);
  // Never more than 4 unacknowledged; the chunk numbers sent, in order: 0 1 2 3, then 4 5 as 0
  // and 1 are acked, then from 2 again once the first `sequence` arrives.
  std::vector<int> chunks;
  for (const auto& f : r.board.from_host) {
    if (f.id == 0x04C) chunks.push_back(f.data[0] | (f.data[1] << 8));
  }
  ASSERT_GE(chunks.size(), 10u);
  EXPECT_EQ((std::vector<int>(chunks.begin(), chunks.begin() + 6)), (std::vector<int>{0, 1, 2, 3, 4, 5}));
  EXPECT_EQ(chunks[6], 2);
  EXPECT_EQ(chunks.back(), 9);
}

TEST(CanToolConfig, LostAcknowledgementsAreRecoveredFromTheBoardsNextChunk) {
  Rig r;
  r.board.info.config_length = 24;  // 4 chunks, all in one window
  r.board.drop_replies_to[can::MsgType::kConfigData] = 4;  // the 4 chunks arrive, their acks do not
  ASSERT_TRUE(r.client.connect().ok());
  std::vector<std::uint8_t> blob(24);
  for (std::size_t i = 0; i < blob.size(); ++i) blob[i] = static_cast<std::uint8_t>(0xA0 + i);
  TransferReport rep;
  const Status s = load_config(r.client, blob, &rep);
  ASSERT_TRUE(s.ok()) << s.message;
  EXPECT_EQ(r.board.loaded, blob);
  // After the timeout the tool resends from chunk 0; the board answers `sequence`, next 4: the
  // tool takes the board's word and commits (no second timeout).
  EXPECT_EQ(rep.rewinds, 1u);
  EXPECT_EQ(rep.sent, 8u);
}

TEST(CanToolConfig, RefusalsAndLengthCheck) {
  {
    Rig r;
    r.board.info.config_length = 12;
    r.board.state = can::BoardState::kArmed;
    ASSERT_TRUE(r.client.connect().ok());
    const Status s = load_config(r.client, std::vector<std::uint8_t>(12, 1));
    EXPECT_EQ(s.code, ExitCode::kRefused);
    EXPECT_EQ(s.reason, can::Reason::kArmed);
    EXPECT_NE(s.message.find("disarm first"), std::string::npos) << s.message;
  }
  {
    // load-config reads and checks the file before touching the bus, then the board's length.
    Rig r;
    r.board.info.config_length = 240;
    const std::string path = ::testing::TempDir() + "blob.bin";
    std::ofstream(path, std::ios::binary) << "short";
    std::ostringstream out, err;
    const Connect connect = [&r](BoardClient*& c) {
      const Status s = r.client.connect();
      c = &r.client;
      return s;
    };
    // Not a blob (no CCFG magic), so TOML, and not valid TOML: exit 2 with the file and line.
    EXPECT_EQ(run_load_config(connect, path, {}, CommandIo{out, err}), 2);
    EXPECT_NE(err.str().find("blob.bin:1: not valid TOML"), std::string::npos) << err.str();
    EXPECT_EQ(r.board.count_from_host(can::MsgType::kConfigControl), 0u);
    EXPECT_EQ(run_load_config(connect, "/nonexistent/blob.bin", {}, CommandIo{out, err}), 9);
    // A good file, a board announcing another length: another layout, exit 7, nothing sent.
    const std::string toml = ::testing::TempDir() + "board.toml";
    ASSERT_EQ(run_config_template(toml, CommandIo{out, err}), 0);
    EXPECT_EQ(run_load_config(connect, toml, {}, CommandIo{out, err}), 7);
    EXPECT_NE(err.str().find("expects a 240-byte configuration blob"), std::string::npos) << err.str();
    EXPECT_EQ(r.board.count_from_host(can::MsgType::kConfigControl), 0u);
    // A board whose BoardInfo announces no blob (length 0) takes none: refused, nothing sent.
    r.board.info.config_length = 0;
    EXPECT_EQ(run_load_config(connect, toml, {}, CommandIo{out, err}), 6);
    EXPECT_NE(err.str().find("takes no configuration blob"), std::string::npos) << err.str();
    EXPECT_EQ(r.board.count_from_host(can::MsgType::kConfigControl), 0u);
    std::remove(path.c_str());
    std::remove(toml.c_str());
  }
}

}  // namespace
}  // namespace comanip::can_tool
