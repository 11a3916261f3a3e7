// The law's explicit instantiations (rcm_law.hpp declares them extern), split by context so that
// a build can give each its own optimisation (the board: this file at -O2, rcm_law_config.cpp at
// -Os; board/joint_ctrl_f405/CMakeLists.txt):
//   - here, what the control interrupt runs: step() with its joint section joint_commands(), and
//     reset() (homing's end) of the float law;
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
template std::uint32_t RcmLaw::joint_commands(const RcmLaw::Sample&, RcmLaw::Out&, float, float, float, float, float);
template void RcmLaw::reset(const RcmLaw::Sample&, const RcmLaw::JointVector&);

}  // namespace comanip::law
