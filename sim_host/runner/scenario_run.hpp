#pragma once
// Runs one scenario: the firmware's law, unchanged, on the simulator's plant in lockstep
// (sim_host/lockstep/), in simulated time; β follows the schedule through staged parameter sets,
// as a host would write them; the organ moves if the scenario says so. Writes the CSV if asked
// and returns the summary. Deterministic: the same scenario and seed give the same CSV bit for bit.
#include <functional>
#include <string>

#include "sim_host/runner/run_summary.hpp"
#include "sim_host/scenario/scenario.hpp"

namespace comanip::sim {

struct RunOptions {
  std::string csv_path;                        // "" : no CSV
  std::function<void(double fraction)> progress;  // called about every 0.5 % of the run
};

struct RunResult {
  RunSummary summary;
  std::string error;  // non-empty: the run could not be done as asked (file not writable, law refused)
  bool board_not_up = false;  // the error is the board's: not armed by t = 0, or a fault then
};

RunResult run_scenario(const Scenario& s, const RunOptions& options = {});

}  // namespace comanip::sim
