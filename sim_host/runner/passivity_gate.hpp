#pragma once
// The passivity gate (firmware/passivity/) on a scenario's gains: the continuous-time check of Y_u
// and Y_e with G(s), at every β the schedule takes (the law's gains are otherwise fixed during a
// run). A ramp moves β monotonically between two of those values; Y_u's binding condition,
// B ≥ β(1 + K_p)ω_c M, only tightens with β, so the values at rest bound the ramp.
#include "sim_host/runner/run_summary.hpp"
#include "sim_host/scenario/scenario.hpp"

namespace comanip::sim {

PassivityVerdict passivity_verdict(const Scenario& s);

}  // namespace comanip::sim
