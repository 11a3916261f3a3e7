// Writes the binary seed corpora of tests/fuzz/corpus/ (run by tests/fuzz/make_corpus.sh): valid
// frames, frame sequences, a configuration blob and parameter records, built with the project's
// own encoders so that the fuzzer starts from inputs the code accepts and goes deep from there.
//   make_corpus DIR    writes DIR/can_node/*, DIR/can_codec/*, DIR/socketcand/*, DIR/param_store/*,
//                      DIR/config_file/reference.toml
#include <bit>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include "firmware/app/can_node.hpp"
#include "firmware/app/param_store_format.hpp"
#include "firmware/can/can_messages.hpp"
#include "firmware/can/can_params.hpp"
#include "firmware/can/can_transfer.hpp"
#include "firmware/can/config_blob.hpp"
#include "firmware/law/rcm_law.hpp"
#include "host_tools/can/tool/config_file.hpp"

namespace {

using namespace comanip;
using Bytes = std::vector<std::uint8_t>;

std::string g_dir;

void write(const std::string& target, const std::string& name, const Bytes& b) {
  const std::string path = g_dir + "/" + target + "/" + name;
  std::ofstream out(path, std::ios::binary);
  out.write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
  if (!out) {
    std::fprintf(stderr, "make_corpus: cannot write %s\n", path.c_str());
    std::exit(1);
  }
}

// ---- can_node: a 4-byte header, then 12-byte records (tests/fuzz/fuzz_can_node.cpp) ---------
constexpr std::uint8_t kNode = 1;

// Each seed is written twice: at the board's 10 kHz and with the preamble at the harness's
// compressed 1 kHz (header [1] bit 0), its waits in milliseconds either way.
struct Script {
  Bytes b;
  std::uint32_t steps_per_ms;
  Script(bool from_boot, bool compressed) : steps_per_ms(compressed ? 1u : 10u) {
    b = {static_cast<std::uint8_t>(from_boot ? 1 : 0), static_cast<std::uint8_t>(compressed ? 1 : 0), 0, 0};
  }
  Script& frame(const can::CanFrame& f) {
    b.insert(b.end(), {0, static_cast<std::uint8_t>(f.id & 0xFF), static_cast<std::uint8_t>(f.id >> 8), f.len});
    b.insert(b.end(), f.data.begin(), f.data.end());
    return *this;
  }
  template <class M>
  Script& send(const M& m, std::uint8_t node = kNode) {
    return frame(can::encode(node, m));
  }
  Script& steps(std::uint32_t n) {  // n in 1 .. 16384
    const std::uint32_t k = n - 1;
    b.insert(b.end(), {2, static_cast<std::uint8_t>(k & 0xFF), static_cast<std::uint8_t>((k >> 8) & 0x3F), 0});
    b.insert(b.end(), 8, 0);
    return *this;
  }
  Script& ms(std::uint32_t t) { return steps(t * steps_per_ms); }
  Script& input(std::uint8_t which, std::initializer_list<std::uint8_t> values) {
    b.insert(b.end(), {3, which, 0, 0});
    Bytes v(values);
    v.resize(8, 0);
    b.insert(b.end(), v.begin(), v.end());
    return *this;
  }
  // A host heartbeat every 100 ms, as a host sends them: n periods.
  Script& alive(int periods) {
    for (int i = 0; i < periods; ++i) send(can::HostHeartbeat{static_cast<std::uint8_t>(i)}).ms(100);
    return *this;
  }
};

void can_node_seeds(bool compressed) {
  const std::string t = "can_node";
  const std::string rate = compressed ? "_1kHz" : "";
  const auto put = [&](const std::string& name, const Bytes& b) { write(t, name + rate, b); };
  const auto script = [&](bool from_boot) { return Script(from_boot, compressed); };
  const can::Command arm{can::CommandCode::kArm, 1};
  // Armed, the host alive for 0.3 s, then silent: the host-silence fault; cleared, armed again.
  put("arm_then_host_silent",
        script(false).send(can::HostHeartbeat{0}).send(arm).steps(10).alive(3).ms(800)
            .send(can::Command{can::CommandCode::kClearFault, 2}).steps(10).send(can::Command{can::CommandCode::kArm, 3})
            .alive(2).send(can::Command{can::CommandCode::kDisarm, 4}).steps(10).b);
  // Every parameter read (in force and staged) and written to its own value, immediately.
  {
    auto s = script(false);
    s.send(can::HostHeartbeat{0});
    const app::CanParamSet set{law::reference_rcm_params().gains, can::LinkParams{}};
    can::for_each_param<app::kJoints>(set, [&](std::uint8_t i, const law::GainSpec&, const float& v, int) {
      s.send(can::ParamRead{i, can::ParamSource::kInForce});
      s.send(can::ParamWrite{i, can::WriteMode::kImmediate, v}).steps(2);
    });
    s.send(can::ParamRead{26, can::ParamSource::kInForce}).send(can::ParamWrite{26, can::WriteMode::kImmediate, 1.0f});
    put("param_read_write_all", s.steps(100).b);
  }
  // Telemetry on while armed, β written (ramped), host timeout changed, saved when idle.
  put("telemetry_beta_save",
        script(false).send(can::ParamWrite{22, can::WriteMode::kImmediate, 100.0f}).send(arm).steps(5)
            .send(can::ParamWrite{0, can::WriteMode::kImmediate, 0.5f}).alive(3)
            .send(can::RampBeta{0.2f, 500, 7}).alive(3).send(can::ParamWrite{23, can::WriteMode::kImmediate, 1.0f})
            .alive(2).send(can::Command{can::CommandCode::kDisarm, 2}).steps(5)
            .send(can::Command{can::CommandCode::kSave, 3}).steps(5).send(can::VersionRequest{}, 0).steps(5).b);
  // A staged gain set: begin, writes, commit; another begun and aborted; a read of the staged set.
  put("staged_session",
        script(false).send(can::Stage{can::StageOp::kBegin, 0}).send(can::ParamWrite{1, can::WriteMode::kStaged, 0.6f})
            .send(can::ParamWrite{6, can::WriteMode::kStaged, 4.0f}).send(can::ParamRead{1, can::ParamSource::kStaged})
            .send(can::Stage{can::StageOp::kCommit, 2}).steps(5).send(can::Stage{can::StageOp::kBegin, 0})
            .send(can::ParamWrite{0, can::WriteMode::kStaged, 0.3f}).send(can::Stage{can::StageOp::kAbort, 0}).steps(5).b);
  // The configuration transfer of the reference configuration, from boot (where it configures the
  // board) and when idle.
  for (const bool boot : {true, false}) {
    std::vector<std::uint8_t> blob(can::kConfigBlobLength);
    law::RcmConfig config = law::reference_rcm_params().config;
    if (compressed) config.control_rate_Hz = config.tick_rate_Hz = 1000.0f;
    can::encode_config_blob(config, blob.data(), blob.size());
    const std::uint32_t crc = can::crc32(blob.data(), blob.size());
    auto s = script(boot);
    s.send(can::ConfigControl{can::ConfigOp::kBegin, 0, static_cast<std::uint16_t>(blob.size()), crc});
    for (std::size_t k = 0; k < can::config_chunk_count(blob.size()); ++k)
      s.send(can::config_chunk(blob.data(), blob.size(), static_cast<std::uint16_t>(k)));
    s.send(can::ConfigControl{can::ConfigOp::kCommit, 0, static_cast<std::uint16_t>(blob.size()), crc}).steps(20);
    // Homed at the index positions (an absolute position for one sample), tared, armed.
    s.input(7, {}).steps(50).send(can::Command{can::CommandCode::kArm, 1}).alive(2);
    put(boot ? "config_transfer_at_boot" : "config_transfer_idle", s.b);
  }
  // The board's inputs while armed: a push on sensor 2 (duties), over-current, bus undervoltage,
  // the e-stop, a driver fault, an overrun.
  put("inputs_while_armed",
        script(false).send(arm).steps(5).input(5, {2, 0x00, 0x40}).alive(2).input(3, {1, 0xFF, 0x0F}).alive(1)
            .send(can::Command{can::CommandCode::kClearFault, 2}).input(3, {1, 0x00, 0x08}).steps(20)
            .send(can::Command{can::CommandCode::kClearFault, 3}).steps(5).send(can::Command{can::CommandCode::kArm, 4})
            .input(2, {0x00, 0x02}).alive(1).input(2, {0x94, 0x0A}).input(0, {1}).steps(10).input(0, {0})
            .send(can::Command{can::CommandCode::kClearFault, 5}).input(1, {4}).steps(5).input(6, {1}).steps(5).b);
  // From boot: requests before any configuration, before homing.
  put("boot_requests",
        script(true).send(can::VersionRequest{}).send(arm).send(can::Command{can::CommandCode::kTare, 1})
            .send(can::ParamWrite{0, can::WriteMode::kImmediate, 0.5f}).steps(200).b);
}

// ---- can_codec: [0] bit 0 set, id, len, data; or [0] = 0 then a configuration blob ------------
void can_codec_seeds() {
  const std::string t = "can_codec";
  int n = 0;
  const auto frame = [&](const can::CanFrame& f) {
    Bytes b{1, static_cast<std::uint8_t>(f.id & 0xFF), static_cast<std::uint8_t>(f.id >> 8), f.len};
    b.insert(b.end(), f.data.begin(), f.data.end());
    write(t, "frame_" + std::to_string(n++), b);
  };
  frame(can::encode(3, can::Command{can::CommandCode::kArm, 9}));
  frame(can::encode(3, can::CommandReply{can::CommandCode::kRampBeta, 9, can::Reason::kFlash, can::BoardState::kFault}));
  frame(can::encode(3, can::RampBeta{0.25f, 1500, 4}));
  frame(can::encode(3, can::Heartbeat{can::BoardState::kArmed, 0x7F, 0x012001, 123456}));
  frame(can::encode(0, can::HostHeartbeat{17}));
  frame(can::encode(3, can::ParamRead{25, can::ParamSource::kStaged}));
  frame(can::encode(3, can::ParamWrite{1, can::WriteMode::kStaged, 0.5f}));
  frame(can::encode(3, can::ParamReply{2, can::ParamOp::kWriteStaged, can::Reason::kNotPassive, 1.5f}));
  frame(can::encode(3, can::Stage{can::StageOp::kCommit, 4}));
  frame(can::encode(3, can::StageReply{can::StageOp::kCommit, can::Reason::kInconsistent, 7, 4}));
  frame(can::encode(3, can::ConfigControl{can::ConfigOp::kBegin, 0, 692, 0xDEADBEEF}));
  frame(can::encode(3, can::ConfigData{115, {1, 2, 3, 4, 0, 0}}));
  frame(can::encode(3, can::ConfigReply{can::ConfigOp::kData, can::Reason::kSequence, 12, 0x12345678}));
  frame(can::encode(0, can::VersionRequest{}));
  frame(can::encode(3, can::Version{1, 0, 1, 0, 0x6F91F1B0}));
  frame(can::encode(3, can::BoardInfo{4, 26, 692, 0xCAFEF00D}));
  frame(can::encode(3, can::TelemetryStatus{200, 0x0123, 0.75f, 12.5f, 3}));
  frame(can::encode(3, can::TelemetryTorques{2, 200, 0.5f, -0.25f, 1.0f, -0.5f}));
  frame(can::encode(3, can::TelemetryMotion{3, 200, 0.1f, 0.08f, -0.2f}));
  Bytes blob(1 + can::kConfigBlobLength, 0);
  can::encode_config_blob(law::reference_rcm_params().config, blob.data() + 1, can::kConfigBlobLength);
  write(t, "blob_reference", blob);
}

// ---- socketcand: [0] chunk pattern, then the stream --------------------------------------------
void socketcand_seeds() {
  const std::string t = "socketcand";
  const auto stream = [&](const std::string& name, std::uint8_t pattern, const std::string& s) {
    Bytes b{pattern};
    b.insert(b.end(), s.begin(), s.end());
    write(t, name, b);
  };
  stream("client_side", 0x1B,
         "< hi >< ok >< ok >< frame 041 12.000345 1122AB >  < frame 07F 0.000001  > < error could not open bus >"
         "< frame 12345678 1.5 00 > < echo >< fdframe 123 1.0 00 >");
  stream("server_side", 0xE4,
         "< open can0 >< rawmode >< send 047 6 1A 0 0 0 80 3F >< send 7ff 0 >< send 1FFFFFFF 1 01 >< bcmmode >"
         "< echo >< add 1 0 123 8 11 22 33 44 55 66 77 88 >");
  stream("garbage_and_split", 0x00, "junk< send 0C1 2 1 7 ><<open can0>>< frame 1 2 3 4 5 6 7 8 9 0 >< hi");
}

// ---- param_store: the two sectors' words ------------------------------------------------------
void param_store_seeds() {
  const std::string t = "param_store";
  namespace ps = app::param_store;
  const std::uint32_t n = ps::record_words();
  const app::CanParamSet set{law::reference_rcm_params().gains, can::LinkParams{}};
  const auto words_of = [&](std::uint32_t sequence) {
    std::vector<std::uint32_t> w(n);
    ps::encode(set, sequence, w.data());
    return w;
  };
  const auto bytes = [&](const std::vector<std::uint32_t>& a, const std::vector<std::uint32_t>& b) {
    Bytes out;
    for (const auto* s : {&a, &b})
      for (std::uint32_t w : *s)
        for (int i = 0; i < 4; ++i) out.push_back(static_cast<std::uint8_t>(w >> (8 * i)));
    return out;
  };
  const std::vector<std::uint32_t> erased(n, ps::kErasedWord);
  write(t, "a_only", bytes(words_of(1), erased));
  write(t, "b_newer", bytes(words_of(7), words_of(8)));
  write(t, "sequence_wrap", bytes(words_of(0xFFFFFFFFu), words_of(0)));
  std::vector<std::uint32_t> torn = words_of(3);
  torn[ps::kHeaderWords + 2] ^= 0x00400000u;  // a flipped bit: the CRC refuses it
  write(t, "a_torn_b_valid", bytes(torn, words_of(2)));
}

void config_file_seeds() {
  const std::string s = can_tool::config_template(law::reference_rcm_params().config);
  write("config_file", "reference.toml", Bytes(s.begin(), s.end()));
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: make_corpus DIR\n");
    return 2;
  }
  g_dir = argv[1];
  can_node_seeds(false);
  can_node_seeds(true);
  can_codec_seeds();
  socketcand_seeds();
  param_store_seeds();
  config_file_seeds();
  return 0;
}
