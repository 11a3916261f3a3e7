// Fuzz target config_file: the board's configuration file of comanip-can load-config
// (host_tools/can/tool/config_file.hpp, docs/can-tool.md) through parse_config_toml and toml++.
// The input is the file's text. A file gives a configuration or an error naming the file; a
// configuration it gives is valid (law::validate with the reference gains, as the parser says),
// and written back as the template (config_template) it parses again to the same configuration,
// bit for bit (the configuration blob's bytes compared).
#include <array>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <string>

#include "firmware/can/config_blob.hpp"
#include "firmware/law/rcm_law.hpp"
#include "host_tools/can/tool/config_file.hpp"
#include "tests/fuzz/fuzz_support.hpp"

namespace {

// crashes/config_file/quoted_key_bracket: a key with ']' and no '[' before it ('e.cs]]'=5) made
// the unknown-key path erase at npos (std::out_of_range through parse_config_toml), fixed since:
// the replay test runs it as a regression input.

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace comanip;
  const std::string text(reinterpret_cast<const char*>(data), size);
  const can_tool::ConfigFileResult r = can_tool::parse_config_toml(text, "fuzz.toml");
  if (!r.config && r.error.empty()) {  // a file of [gains] alone
    FUZZ_CHECK(!r.gains.empty(), "neither a configuration, nor gains, nor an error");
    return 0;
  }
  if (!r.config) {
    FUZZ_CHECK(r.error.rfind("fuzz.toml", 0) == 0, "an error without the file's name: '%s'", r.error.c_str());
    return 0;
  }
  law::RcmParams p = law::reference_rcm_params();
  p.config = *r.config;
  FUZZ_CHECK(!law::validate(p), "a configuration law::validate refuses was accepted");
  const can_tool::ConfigFileResult again = can_tool::parse_config_toml(can_tool::config_template(*r.config), "again");
  FUZZ_CHECK(again.config.has_value(), "the template of an accepted configuration is refused: %s", again.error.c_str());
  std::array<std::uint8_t, can::kConfigBlobLength> a{}, b{};
  can::encode_config_blob(*r.config, a.data(), a.size());
  can::encode_config_blob(*again.config, b.data(), b.size());
  FUZZ_CHECK(std::memcmp(a.data(), b.data(), a.size()) == 0, "template round trip changes the configuration");
  return 0;
}
