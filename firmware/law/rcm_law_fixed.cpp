// The fixed-point law's explicit instantiation (rcm_law.cpp has the list of what is where, and
// why): the FPU-less Cortex-M3 build's, tested on the host and the emulated Cortex-M4F.
#include "firmware/law/rcm_law.hpp"

namespace comanip::law {

template class ComanipLaw<RcmArm, math::Q7_24>;

}  // namespace comanip::law
