#pragma once
// The summary as JSON (for scripts and sweeps) and as the table the command prints.
#include <nlohmann/json.hpp>
#include <string>

#include "sim_host/runner/run_summary.hpp"

namespace comanip::sim {

nlohmann::json summary_json(const RunSummary& r);
std::string summary_table(const RunSummary& r);

}  // namespace comanip::sim
