#pragma once
// The passivity gate (firmware/passivity/, docs/passivity.md) as the CAN node asks it: the
// continuous-time check of Y_u and Y_e with G(s) over the arm's workspace, on the whole set a write
// would put in force. `S` is the check's scalar: double on the host, float on a board (its grid
// preset). A separate header: the check is ~40 KB of code, linked only where a gate is built.
#include "firmware/app/can_node.hpp"
#include "firmware/passivity/rcm_passivity.hpp"

namespace comanip::app {

// The verdict alone (kDiagnostics = false): the node refuses with `not_passive` and reports no
// more, so the sampled-data warning and the directions are neither computed nor linked (half the
// check's time, docs/passivity.md §6).
template <class S>
bool rcm_gains_passive(void* /*context*/, const law::RcmParams& set) {
  return passivity::check_rcm<S, /*kDiagnostics=*/false>(set).passive();
}

template <class S>
PassivityGate rcm_passivity_gate() {
  return PassivityGate{&rcm_gains_passive<S>, nullptr};
}

}  // namespace comanip::app
