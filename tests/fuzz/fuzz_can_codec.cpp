// Fuzz target can_codec: the CAN protocol's codec (firmware/can/can_messages.hpp) and the
// configuration blob (firmware/can/config_blob.hpp, can_transfer.hpp).
//
// Input, by its first byte:
//   bit 0 set: a frame: [1..2] id (little-endian, all 16 bits), [3] length (all 8 bits: the codec
//              must refuse any length but the message's), [4..11] data. Decoded as every message
//              type; a message that decodes is encoded again and must give the same frame back
//              (id, length, and the data bytes but ParamReply's reserved byte 3, and one code of
//              TelemetryMotion's q beyond ±8, where a float cannot carry the code: see below).
//   bit 0 clear: the rest is a configuration blob. Decoded onto the reference configuration; a blob
//              that decodes is encoded again and must give the same bytes back, its config goes
//              through law::validate (the board's next check), and chunked as ConfigData and
//              reassembled it must give the same bytes again.
#include <array>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <type_traits>
#include <vector>

#include "firmware/can/can_messages.hpp"
#include "firmware/can/can_transfer.hpp"
#include "firmware/can/config_blob.hpp"
#include "firmware/law/rcm_law.hpp"
#include "tests/fuzz/fuzz_support.hpp"

namespace comanip::fuzz {
namespace {

using can::CanFrame;
using can::DecodeStatus;

bool same_frame(const CanFrame& a, const CanFrame& b, int ignored_byte = -1) {
  if (a.id != b.id || a.len != b.len) return false;
  for (std::size_t i = 0; i < a.len && i < 8; ++i) {
    if (static_cast<int>(i) != ignored_byte && a.data[i] != b.data[i]) return false;
  }
  return true;
}

// Decodes `f` as M; if it decodes, encode(node, m) must be `f` again.
template <class M>
int round_trip(const CanFrame& f, const char* name, int ignored_byte = -1) {
  M m{};
  const DecodeStatus s = can::decode(f, m);
  FUZZ_CHECK(s == DecodeStatus::kOk || s == DecodeStatus::kWrongType || s == DecodeStatus::kWrongLength ||
                 s == DecodeStatus::kBadField,
             "%s: decode status %d", name, static_cast<int>(s));
  if (s != DecodeStatus::kOk) return 0;
  FUZZ_CHECK(f.id <= can::kMaxStandardId, "%s: decoded an id 0x%X above 11 bits", name, f.id);
  CanFrame back = can::encode(can::node_of(f.id), m);
  if constexpr (std::is_same_v<M, can::TelemetryMotion>) {
    // Where the format does not allow an exact round trip: a float holds q = code / 10^6 to within
    // half its ulp, 2^-21 at |q| ≥ 8, about one code; from |code| = 8,000,011 on (|q| > 8 rad or
    // m, past every joint's range) some codes come back one off (184,840 of the 2^24 codes;
    // counted by hand over all of them). Accepted there, and only there.
    const std::int32_t sent = can::get_i24(f, 3), got = can::get_i24(back, 3);
    if (sent != got && (sent >= 8000000 || sent <= -8000000) && (sent - got == 1 || got - sent == 1))
      can::put_i24(back, 3, sent);
  }
  FUZZ_CHECK(same_frame(f, back, ignored_byte), "%s: id 0x%03X len %u: decode then encode gives id 0x%03X len %u",
             name, f.id, f.len, back.id, back.len);
  return 1;
}

void frame_case(Bytes& in) {
  CanFrame f{};
  f.id = in.u16();
  f.len = in.u8();
  for (auto& d : f.data) d = in.u8();
  int decoded = 0;
  decoded += round_trip<can::Command>(f, "Command");
  decoded += round_trip<can::CommandReply>(f, "CommandReply");
  decoded += round_trip<can::RampBeta>(f, "RampBeta");
  decoded += round_trip<can::Heartbeat>(f, "Heartbeat");
  decoded += round_trip<can::HostHeartbeat>(f, "HostHeartbeat");
  decoded += round_trip<can::ParamRead>(f, "ParamRead");
  decoded += round_trip<can::ParamWrite>(f, "ParamWrite");
  decoded += round_trip<can::ParamReply>(f, "ParamReply", /*reserved*/ 3);
  decoded += round_trip<can::Stage>(f, "Stage");
  decoded += round_trip<can::StageReply>(f, "StageReply");
  decoded += round_trip<can::ConfigControl>(f, "ConfigControl");
  decoded += round_trip<can::ConfigData>(f, "ConfigData");
  decoded += round_trip<can::ConfigReply>(f, "ConfigReply");
  decoded += round_trip<can::VersionRequest>(f, "VersionRequest");
  decoded += round_trip<can::Version>(f, "Version");
  decoded += round_trip<can::BoardInfo>(f, "BoardInfo");
  decoded += round_trip<can::TelemetryStatus>(f, "TelemetryStatus");
  decoded += round_trip<can::TelemetryTorques>(f, "TelemetryTorques");
  decoded += round_trip<can::TelemetryMotion>(f, "TelemetryMotion");
  // One type, one decoder: a frame is never two messages.
  FUZZ_CHECK(decoded <= 1, "id 0x%03X len %u decodes as %d message types", f.id, f.len, decoded);
}

void blob_case(const std::uint8_t* bytes, std::size_t n) {
  static const law::RcmParams reference = law::reference_rcm_params();
  law::RcmConfig c = reference.config;
  const can::BlobDecode d = can::decode_config_blob(bytes, n, c);
  FUZZ_CHECK(!d || d.error != can::BlobError::kOk, "a decode error without a reason");
  (void)can::describe(d.error);
  (void)can::reason_of(d.error);
  if (d) return;
  FUZZ_CHECK(n == can::kConfigBlobLength, "decoded %zu bytes, the blob is %zu", n, can::kConfigBlobLength);
  std::array<std::uint8_t, can::kConfigBlobLength> back{};
  FUZZ_CHECK(can::encode_config_blob(c, back.data(), back.size()) == n, "encode length");
  FUZZ_CHECK(std::memcmp(back.data(), bytes, n) == 0, "decode then encode of a blob differs");
  // What the board does next: the whole set validated (UB or a crash here is a bug; a refusal is not).
  law::RcmParams p = reference;
  p.config = c;
  (void)law::validate(p);
  // The transfer: chunks of 6 bytes, reassembled.
  std::array<std::uint8_t, can::kConfigBlobLength> again{};
  const std::size_t chunks = can::config_chunk_count(n);
  for (std::size_t k = 0; k < chunks; ++k) {
    const can::ConfigData chunk = can::config_chunk(bytes, n, static_cast<std::uint16_t>(k));
    const CanFrame f = can::encode(1, chunk);
    can::ConfigData got{};
    FUZZ_CHECK(can::decode(f, got) == DecodeStatus::kOk, "chunk %zu does not decode", k);
    FUZZ_CHECK(can::store_config_chunk(got, again.data(), again.size()), "chunk %zu not stored", k);
  }
  FUZZ_CHECK(std::memcmp(again.data(), bytes, n) == 0, "the blob chunked and reassembled differs");
}

}  // namespace
}  // namespace comanip::fuzz

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace comanip::fuzz;
  if (size < 1) return -1;
  if ((data[0] & 1u) != 0u) {
    Bytes in(data + 1, size - 1);
    frame_case(in);
  } else {
    blob_case(data + 1, size - 1);
  }
  return 0;
}
