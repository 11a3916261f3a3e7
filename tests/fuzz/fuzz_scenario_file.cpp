// Fuzz target scenario_file: the simulator's scenario files (sim_host/scenario/scenario_file.hpp,
// docs/scenarios.md) through parse_scenario, toml++ (Debian's libtomlplusplus) included. The input
// is the file's text. A file is a scenario or an error naming the file; never a crash, undefined
// behaviour or an exception out of the parser.
#include <cstddef>
#include <cstdint>
#include <string>
#include <variant>

#include "sim_host/scenario/scenario_file.hpp"
#include "tests/fuzz/fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace comanip;
  const std::string text(reinterpret_cast<const char*>(data), size);
  const sim::ScenarioOrError r = sim::parse_scenario(text, "fuzz.toml");
  if (const auto* e = std::get_if<sim::ScenarioError>(&r)) {
    FUZZ_CHECK(e->file == "fuzz.toml" && !e->message.empty(), "an error without its file or message: '%s'",
               e->text().c_str());
  }
  return 0;
}
