#pragma once
// The law for the 4-joint RCM arm, in the two builds the product ships: float (Cortex-M4F, host)
// and Q7.24 fixed point for the per-joint path (the FPU-less Cortex-M3 build to come). Both are
// instantiated once, in rcm_law.cpp.
#include "firmware/arm/rcm_arm.hpp"
#include "firmware/law/comanip_law.hpp"
#include "firmware/math/fixed_point.hpp"

namespace comanip::law {

using RcmArm = arm::RcmArm4<float>;
using RcmLaw = ComanipLaw<RcmArm, float>;
using RcmLawFixed = ComanipLaw<RcmArm, math::Q7_24>;
using RcmParams = RcmLaw::Params;

extern template class ComanipLaw<RcmArm, float>;
extern template class ComanipLaw<RcmArm, math::Q7_24>;

// A complete, consistent parameter set for the reference MC²E-like arm of docs/control-law.md "The reference arm" (the one
// the simulator models): what a fresh board starts from before its configuration file is loaded.
// The figures are plausible assumptions (MC²E's are unpublished) and are listed in
// docs/control-law.md.
RcmParams reference_rcm_params();

}  // namespace comanip::law
