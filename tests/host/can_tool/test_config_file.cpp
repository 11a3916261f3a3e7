// The configuration file (host_tools/can/tool/config_file.*): the template of the reference
// configuration read back equals it, every refusal names the file, the line and the key, and
// load-config sends the file's blob to a (fake) board.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <sstream>

#include "fake_board.hpp"
#include "firmware/can/config_blob.hpp"
#include "firmware/law/rcm_law.hpp"
#include "host_tools/can/tool/commands.hpp"
#include "host_tools/can/tool/config_file.hpp"

namespace comanip::can_tool {
namespace {

std::vector<std::uint32_t> loaded_bits(const law::RcmConfig& c) {
  std::vector<std::uint32_t> v;
  law::for_each_config_field(c, [&](const law::ConfigField& f, const auto& x) {
    if (f.role == law::FieldRole::kLoaded) v.push_back(can::blob_detail::bits_of(x));
  });
  return v;
}

const std::string& reference_text() {
  static const std::string t = config_template(law::reference_rcm_params().config);
  return t;
}

// The template with the line that starts with `key = ` replaced by `line` (or removed).
std::string edited(const std::string& key, const std::string& line, int occurrence = 0) {
  std::istringstream in(reference_text());
  std::string out, l;
  int seen = 0;
  bool done = false;
  while (std::getline(in, l)) {
    if (!done && l.rfind(key + " = ", 0) == 0 && seen++ == occurrence) {
      done = true;
      if (!line.empty()) out += line + "\n";
      continue;
    }
    out += l + "\n";
  }
  EXPECT_TRUE(done) << key;
  return out;
}
// The 1-based line of the first line starting with `key = ` (its `occurrence`-th).
int line_of(const std::string& text, const std::string& key, int occurrence = 0) {
  std::istringstream in(text);
  std::string l;
  int n = 0, seen = 0;
  while (std::getline(in, l)) {
    ++n;
    if (l.rfind(key + " = ", 0) == 0 && seen++ == occurrence) return n;
  }
  return -1;
}

std::string error_of(const std::string& text) {
  const ConfigFileResult r = parse_config_toml(text, "arm42.toml");
  EXPECT_FALSE(r.config.has_value());
  return r.error;
}

TEST(CanToolConfigFile, TheTemplateReadBackIsTheReferenceConfiguration) {
  const law::RcmConfig ref = law::reference_rcm_params().config;
  const ConfigFileResult r = parse_config_toml(reference_text(), "reference.toml");
  ASSERT_TRUE(r.config.has_value()) << r.error;
  EXPECT_EQ(loaded_bits(*r.config), loaded_bits(ref));  // bit for bit: floats written to round-trip
  // Every loaded field is in the template, the biases are not; units are in the comments.
  const std::string& t = reference_text();
  EXPECT_NE(t.find("[sensor1]"), std::string::npos);
  EXPECT_NE(t.find("[[motors]]  # motors[3]"), std::string::npos);
  EXPECT_NE(t.find("handle_to_tip_m = 0.25  # m"), std::string::npos) << t;
  EXPECT_NE(t.find("torque_constant_NmA = 0.02  # N.m/A"), std::string::npos);
  EXPECT_NE(t.find("counter_bits = 16  # bit"), std::string::npos);
  EXPECT_NE(t.find("calibration = [  # rows: N/V N/V N/V N.m/V N.m/V N.m/V"), std::string::npos);
  EXPECT_NE(t.find("joint_min = [-0.6, -0.3, -3.1415927, 0.02]  # rad, rad, rad, m"), std::string::npos) << t;
  EXPECT_EQ(t.find("bias_V ="), std::string::npos);
  EXPECT_EQ(t.find("nan"), std::string::npos);
  // Edited values come through, integers as floats too.
  const ConfigFileResult e = parse_config_toml(edited("handle_to_tip_m", "handle_to_tip_m = 0.3"), "x.toml");
  ASSERT_TRUE(e.config.has_value()) << e.error;
  EXPECT_EQ(e.config->arm.handle_to_tip_m, 0.3f);
  const ConfigFileResult i = parse_config_toml(edited("gear_ratio", "gear_ratio = -80", 1), "x.toml");
  ASSERT_TRUE(i.config.has_value()) << i.error;
  EXPECT_EQ(i.config->motors[1].gear_ratio, -80.0f);
}

TEST(CanToolConfigFile, RefusalsNameTheFileTheLineAndTheKey) {
  std::string t = edited("handle_to_tip_m", "handel_to_tip_m = 0.25");
  EXPECT_EQ(error_of(t), fmt::format("arm42.toml:{}: unknown key 'arm.handel_to_tip_m'", line_of(t, "handel_to_tip_m")));
  t = edited("gear_ratio", "gear_ratio = \"hundred\"", 2);
  EXPECT_EQ(error_of(t),
            fmt::format("arm42.toml:{}: key 'motors[2].gear_ratio': expected a number", line_of(t, "gear_ratio", 2)));
  t = edited("counter_bits", "counter_bits = 300", 3);
  EXPECT_EQ(error_of(t), fmt::format("arm42.toml:{}: key 'encoders[3].counter_bits': 300 is out of 0..255 (a u8)",
                                     line_of(t, "counter_bits", 3)));
  t = edited("counter_bits", "counter_bits = 16.0", 1);
  EXPECT_NE(error_of(t).find("key 'encoders[1].counter_bits': expected an integer 0..255"), std::string::npos);
  t = edited("rail_margin_counts", "rail_margin_counts = -1");
  EXPECT_NE(error_of(t).find("key 'sensor1.rail_margin_counts': -1 is out of 0..65535 (a u16)"), std::string::npos);
  t = edited("duty_limit", "duty_limit = nan");
  EXPECT_EQ(error_of(t), fmt::format("arm42.toml:{}: key 'duty_limit': not a finite number", line_of(t, "duty_limit")));
  t = edited("duty_limit", "duty_limit = 1e39");
  EXPECT_NE(error_of(t).find("key 'duty_limit': out of the float32 range"), std::string::npos);
  // The biases are the tare's.
  t = edited("volts_per_count", "volts_per_count = 0.0008056640625\nbias_V = [1.65, 1.65, 1.65, 1.65, 1.65, 1.65]", 1);
  EXPECT_EQ(error_of(t), fmt::format("arm42.toml:{}: key 'sensor2.bias_V': the sensors' biases are set by the board's "
                                     "tare (`comanip-can tare`), not by the file",
                                     line_of(t, "bias_V")));
  // Shapes: a row of 5, a seventh row, a list for a number, a number for a list.
  t = edited("carried_com_m", "carried_com_m = [0.0, 0.0, -0.12, 1.0]");
  EXPECT_NE(error_of(t).find(fmt::format("arm42.toml:{}: key 'sensor1.carried_com_m[3]': no such element",
                                         line_of(t, "carried_com_m"))),
            std::string::npos)
      << error_of(t);
  t = edited("pitch_tilt_rad", "pitch_tilt_rad = [0.6]");
  EXPECT_NE(error_of(t).find("key 'arm.pitch_tilt_rad': expected a number, not a list"), std::string::npos);
  t = edited("gravity_mps2", "gravity_mps2 = -9.81");
  EXPECT_NE(error_of(t).find("key 'arm.gravity_mps2': expected a list or a table"), std::string::npos);
  t = edited("gravity_mps2", "gravity_mps2 = [0.0, -9.81]");
  EXPECT_EQ(error_of(t), "arm42.toml: missing key 'arm.gravity_mps2[2]': every field is required "
                         "(`comanip-can config-template` writes them all)");
  // A missing field is not taken from anywhere: refused, the first named and the rest counted.
  t = edited("resistance_ohm", "", 3);
  EXPECT_EQ(error_of(t), "arm42.toml: missing key 'motors[3].resistance_ohm': every field is required "
                         "(`comanip-can config-template` writes them all)");
  t = reference_text();
  const std::size_t from = t.find("calibration = [");
  t.erase(from, t.find("\n]\n", from) + 3 - from);  // sensor 1's whole matrix
  EXPECT_NE(error_of(t).find("missing key 'sensor1.calibration[0][0]' and 35 more"), std::string::npos) << error_of(t);
  // Not TOML.
  t = "control_rate_Hz = 10000.0\nthis is not toml\n";
  EXPECT_NE(error_of(t).find("arm42.toml:2: not valid TOML"), std::string::npos) << error_of(t);
  // Valid alone, refused by law::validate: the key and its line.
  t = edited("torque_constant_NmA", "torque_constant_NmA = -0.02", 2);
  EXPECT_EQ(error_of(t), fmt::format("arm42.toml:{}: key 'motors[2].torque_constant_NmA': out of range",
                                     line_of(t, "torque_constant_NmA", 2)));
  t = edited("tick_rate_Hz", "tick_rate_Hz = 15000.0");
  EXPECT_NE(error_of(t).find(fmt::format("arm42.toml:{}: key 'tick_rate_Hz': inconsistent", line_of(t, "tick_rate_Hz"))),
            std::string::npos)
      << error_of(t);
  t = edited("handle_to_tip_m", "handle_to_tip_m = -0.25");
  EXPECT_NE(error_of(t).find(fmt::format("arm42.toml:{}: key 'arm.handle_to_tip_m': out of range",
                                         line_of(t, "handle_to_tip_m"))),
            std::string::npos);
  // A field that only a check across fields refuses: the key validate() names, at its line.
  t = edited("rail_margin_counts", "rail_margin_counts = 2048", 1);
  EXPECT_EQ(error_of(t), fmt::format("arm42.toml:{}: key 'sensor2.rail_margin_counts': out of range",
                                     line_of(t, "rail_margin_counts", 1)));
}

TEST(CanToolConfigFile, LoadConfigSendsTheFilesBlob) {
  test::FakeClock clock;
  test::FakeBoard board{clock};
  board.info.config_length = static_cast<std::uint16_t>(can::kConfigBlobLength);
  BoardClient client{board, clock, ClientOptions{1, 0.1, 2, std::uint8_t{0}}};
  const Connect connect = [&](BoardClient*& c) {
    const Status s = client.connect();
    c = &client;
    return s;
  };
  const std::string path = ::testing::TempDir() + "arm42.toml";
  {
    std::ofstream(path) << edited("handle_to_tip_m", "handle_to_tip_m = 0.3");
  }
  std::ostringstream out, err;
  // --check: no bus; --blob writes the binary form.
  const std::string blob_path = ::testing::TempDir() + "arm42.blob";
  ASSERT_EQ(run_load_config(connect, path, {true, blob_path}, CommandIo{out, err}), 0) << err.str();
  EXPECT_NE(out.str().find("175 fields, valid alone"), std::string::npos) << out.str();
  EXPECT_EQ(board.count_from_host(can::MsgType::kConfigControl), 0u);
  ASSERT_EQ(run_load_config(connect, path, {}, CommandIo{out, err}), 0) << err.str();
  law::RcmConfig expected = law::reference_rcm_params().config;
  expected.arm.handle_to_tip_m = 0.3f;
  std::vector<std::uint8_t> blob(can::kConfigBlobLength);
  can::encode_config_blob(expected, blob.data(), blob.size());
  EXPECT_EQ(board.loaded, blob);
  EXPECT_NE(out.str().find("configuration of 692 bytes loaded (116 chunks"), std::string::npos) << out.str();
  // The binary blob written by --blob loads the same.
  board.loaded.clear();
  ASSERT_EQ(run_load_config(connect, blob_path, {}, CommandIo{out, err}), 0) << err.str();
  EXPECT_EQ(board.loaded, blob);
  // A corrupted binary blob is refused before the bus: a NaN named by its field.
  {
    std::vector<std::uint8_t> bad = blob;
    bad[12] = 0x00;
    bad[13] = 0x00;
    bad[14] = 0xC0;
    bad[15] = 0x7F;  // control_rate_Hz = NaN
    std::ofstream(blob_path, std::ios::binary).write(reinterpret_cast<const char*>(bad.data()),
                                                     static_cast<std::streamsize>(bad.size()));
  }
  EXPECT_EQ(run_load_config(connect, blob_path, {}, CommandIo{out, err}), 2);
  EXPECT_NE(err.str().find("a field is not a finite number: control_rate_Hz"), std::string::npos) << err.str();
  // The board refuses (its gate, say): exit 6 with its reason.
  board.loaded.clear();
  std::remove(path.c_str());
  std::remove(blob_path.c_str());
}

}  // namespace
}  // namespace comanip::can_tool
