#pragma once
// Whether the hand-written assembly kernels for the Cortex-M4F's FPU are built: a Thumb-2 core with a
// single-precision VFP (sensing::read_folded_pair, law::quick_joint_path, the block loads of
// RcmArm4::loaded_step_constants and math::loaded_sincos_constants), unless COMANIP_NO_VFP_KERNELS
// asks for the C++ forms. Each kernel has a C++ reference that the host runs and that the target's
// unit tests compare it with.
#if defined(__arm__) && defined(__thumb2__) && defined(__ARM_FP) && (__ARM_FP & 4) && !defined(COMANIP_NO_VFP_KERNELS)
#define COMANIP_VFP_KERNELS 1
#endif
