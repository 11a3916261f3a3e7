#pragma once
// Scenario files (TOML; the schema is docs/scenarios.md). Loading either gives a complete,
// checked Scenario or the first error with its file, line and key: unknown keys, wrong types,
// values out of range and sets the law refuses as a whole are all refused here, before anything
// runs. (Whether the gains are passive is the runner's question, asked of the loaded scenario.)
#include <string>
#include <variant>

#include "sim_host/scenario/scenario.hpp"
#include "sim_host/scenario/toml_fields.hpp"

namespace comanip::sim {

// Either the scenario or what is wrong with the file.
using ScenarioOrError = std::variant<Scenario, ScenarioError>;

ScenarioOrError load_scenario_file(const std::string& path);
// The same from text in memory; `name` stands for the file in messages.
ScenarioOrError parse_scenario(const std::string& text, const std::string& name);

}  // namespace comanip::sim
