// The law's explicit instantiations (rcm_law.hpp declares them extern), split by context:
//   - here, what the control interrupt runs: step() and reset() (homing's end) of the float law;
//   - rcm_law_config.cpp, the main loop's side: stage() and its parameter checks, the accessors,
//     the reference set;
//   - rcm_law_fixed.cpp, the whole fixed-point law (the FPU-less build's). The board image does
//     not link that file, so none of its copies of the code both laws share (the parameter checks,
//     the sensor folding) can stand in for the board's own.
// Every member of ComanipLaw<RcmArm, float> must be named in one of the two lists: one left out
// and not inlined at a call fails to link (a Debug build shows it first).
#include "firmware/law/rcm_law.hpp"

namespace comanip::law {

template void RcmLaw::step(const RcmLaw::Sample&, RcmLaw::Out&);
template RcmLaw::Out RcmLaw::step(const RcmLaw::Sample&);
template void RcmLaw::reset(const RcmLaw::Sample&, const RcmLaw::JointVector&);
template void RcmLaw::swap_in_committed_set();

}  // namespace comanip::law
