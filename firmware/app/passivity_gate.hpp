#pragma once
// The passivity gate (firmware/passivity/, docs/passivity.md) as the CAN node asks it: the
// continuous-time check of Y_u and Y_e with G(s) over the arm's workspace, on the whole set a write
// would put in force. `S` is the check's scalar: double on the host, float on a board (its grid
// preset). A separate header: the check is ~40 KB of code, linked only where a gate is built.
#include <cstdint>

#include "firmware/app/can_node.hpp"
#include "firmware/passivity/rcm_passivity.hpp"

namespace comanip::app {

// can::GateDetail carries passivity::Condition's value in three bits.
static_assert(static_cast<int>(passivity::Condition::kIntegratorResidue) == 1 &&
              static_cast<int>(passivity::Condition::kAllFrequencies) == 6);

// The verdict and what binds (kDiagnostics = false: the sampled-data warning is neither computed
// nor linked, half the check's time, docs/passivity.md §6; a refused port's joint is). The port
// named is the first that fails, the surgeon's Y_u before the organ's Y_e.
template <class S>
GateVerdict rcm_gate_verdict(void* /*context*/, const law::RcmParams& set) {
  const auto report = passivity::check_rcm<S, /*kDiagnostics=*/false>(set);
  if (report.passive()) return {true, {}};
  if (report.error) return {false, {}};
  const bool organ = report.surgeon.passive;
  const auto& port = organ ? report.organ : report.surgeon;
  const int joint = port.joint >= 0 && port.joint < 15 ? port.joint + 1 : 0;
  return {false, {static_cast<std::uint8_t>(port.binding), organ, static_cast<std::uint8_t>(joint)}};
}

template <class S>
PassivityGate rcm_passivity_gate() {
  return PassivityGate{&rcm_gate_verdict<S>, nullptr};
}

}  // namespace comanip::app
