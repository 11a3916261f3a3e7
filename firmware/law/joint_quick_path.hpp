#pragma once
// The per-joint path of the control step (DESIGN.md §2 steps 5–7) where nothing limits it, for all
// joints at once: for each joint j, from the record's τ_d, τ_e and q̇ and the feedforward Ĝ_g + Ĉq̇,
//
//   ε_τ = τ_d − τ_e,   τ = ff − B q̇ + τ_d + K_p ε_τ + I,   I = clamp(I + K_i T ε_τ, ±bound)   (eq. 4, 2)
//   d = (R/(N k_t) τ + k_t N q̇) / V_bus                                                       (the duty)
//
// the PI's tentative command and the duty it needs (control::JointChannel::tentative,
// control::duty_for_torque_emf, the same expressions), and the quick test that accepts it as it is
// (|τ| ≤ L and control::duty_certainly_reachable). A joint that passes has its integral stored and
// its ε_τ, τ and duty written; a joint that fails is marked in `slow` and nothing of it is stored
// but the tentative values in the record (and its feedforward, for the exact path), which the
// law's exact path (the reachable range and the anti-windup, ComanipLaw::joint_commands) then
// overwrites. Also each motor's current from its ADC3
// count and the over-current test's sign bits (the law's kOverCurrent).
//
// Why a function of its own: on the Cortex-M4F the four joints are one assembly block
// (docs/target-benchmarks.md). GCC loads each coefficient with its own VLDR and stores each
// result with its own VSTR; here each joint's seven coefficients and each motor's three come with
// one VLDM, the four joints' ε_τ, τ, current and duty leave with one VSTM of sixteen registers
// (the record's eps, tau, current_A and duty arrays are consecutive) and the duties again with one
// into the caller's duty array: ≈38 instructions a joint where GCC's code took ≈55 (the block is
// 154 for four joints and four motors; docs/target-benchmarks.md §1). The same operations in
// the same order as the reference below as GCC compiles it for the target (its multiply-adds fused
// where GCC fuses them), so the same bits: tests/unit/law/joint_quick_path_test.cpp compares the
// two on the target, the reference is what the host runs.
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>

#include "firmware/control/joint_channel.hpp"
#include "firmware/control/motor_model.hpp"
#include "firmware/law/law_io.hpp"
#include "firmware/math/vfp_kernels.hpp"

namespace comanip::law {

// What the quick path reads of a joint, in the order it loads them (one VLDM).
struct QuickJointCoefficients {
  float kp;                  // K_p
  float ki_T;                // K_i · T
  float damping;             // B
  float integral_bound;      // |I| ≤ this
  float volts_per_torque;    // R/(N k_t)
  float back_emf_per_speed;  // k_t N
  float torque_limit;        // L
};
// A motor's current sense: amps = (count − zero) · amps_per_count; over when |amps| > limit_A.
struct CurrentSenseCoefficients {
  float zero_counts, amps_per_count, limit_A;
};
// The joints' records then the motors', consecutive: the assembly walks both with one pointer.
template <int n>
struct QuickJointTable {
  std::array<QuickJointCoefficients, static_cast<std::size_t>(n)> joint{};
  std::array<CurrentSenseCoefficients, static_cast<std::size_t>(n)> current{};
};
static_assert(sizeof(QuickJointCoefficients) == 7 * sizeof(float) && sizeof(CurrentSenseCoefficients) == 3 * sizeof(float));
static_assert(offsetof(QuickJointTable<4>, current) == 4 * sizeof(QuickJointCoefficients));

// Per step: 1/V_bus, the test's back-EMF weight 2^-18/V_bus and its bound (both 0 in undervoltage,
// where the test never passes).
struct QuickJointScalars {
  float inv_bus_V, emf_weight, duty_test_bound;
};

struct QuickJointResult {
  std::uint32_t slow;                 // bit j: joint j failed the quick test (the exact path decides)
  std::uint32_t current_excess_bits;  // OR of the bits of limit − |amps|: bit 31 set iff a motor is over
};

// Each motor's current into the record (control::motor_current_A's expression), and the OR of
// the bits of limit − |amps| (bit 31: some motor over its limit; i is finite, so no NaN).
template <int n>
inline std::uint32_t motor_currents(const QuickJointTable<n>& k,
                                    const std::array<std::uint16_t, static_cast<std::size_t>(n)>& current_counts,
                                    Telemetry<n>& t) {
  std::uint32_t excess_bits = 0;
  for (std::size_t j = 0; j < static_cast<std::size_t>(n); ++j) {
    const CurrentSenseCoefficients& m = k.current[j];
    const float amps = (static_cast<float>(current_counts[j]) - m.zero_counts) * m.amps_per_count;
    const float excess = m.limit_A - std::fabs(amps);
    std::uint32_t bits;
    std::memcpy(&bits, &excess, sizeof bits);
    excess_bits |= bits;
    t.current_A[j] = amps;
  }
  return excess_bits;
}

// The reference form (the host's, and the target's test of the assembly). `channels`' integrals
// are read, and written where a joint passes. `ff` is Ĝ_g + Ĉq̇ per joint; the exact path's joints
// have theirs copied into `slow_ff`.
template <int n>
inline QuickJointResult quick_joint_path_reference(const QuickJointTable<n>& k, const QuickJointScalars& g,
                                                   const std::array<float, static_cast<std::size_t>(n)>& ff,
                                                   std::array<control::JointChannel<float>, static_cast<std::size_t>(n)>& channels,
                                                   const std::array<std::uint16_t, static_cast<std::size_t>(n)>& current_counts,
                                                   Telemetry<n>& t, std::array<float, static_cast<std::size_t>(n)>& duty,
                                                   std::array<float, static_cast<std::size_t>(n)>& slow_ff) {
  QuickJointResult r{0u, 0u};
  for (std::size_t j = 0; j < static_cast<std::size_t>(n); ++j) {
    const QuickJointCoefficients& c = k.joint[j];
    const float qd = t.qd[j];
    const control::JointChannel<float>::Tentative tent =
        channels[j].tentative(t.tau_d[j], t.tau_e[j], qd, ff[j], c.kp, c.ki_T, c.damping, c.integral_bound);
    const float emf_V = c.back_emf_per_speed * qd;
    const float d = control::duty_for_torque_emf(c.volts_per_torque, tent.tau, emf_V, g.inv_bus_V);
    t.eps[j] = tent.eps;
    t.tau[j] = tent.tau;
    t.duty[j] = d;
    duty[j] = d;
    if (!(c.torque_limit < std::fabs(tent.tau)) &&
        control::duty_certainly_reachable(d, emf_V, g.emf_weight, g.duty_test_bound)) {
      channels[j].accept_integral(tent);
    } else {
      r.slow |= 1u << j;
      slow_ff[j] = ff[j];
    }
  }
  r.current_excess_bits = motor_currents<n>(k, current_counts, t);
  return r;
}

#if defined(COMANIP_VFP_KERNELS)
#define COMANIP_QUICK_JOINT_PATH_VFP 1
// The assembly reaches the record through one base, &t.eps[0]: τ_d, τ_e and q̇ below it, the four
// result arrays from it on; the integrals through &channels[0]'s at a stride of two floats.
static_assert(offsetof(Telemetry<4>, tau_d) + 16 == offsetof(Telemetry<4>, eps));
static_assert(offsetof(Telemetry<4>, tau_e) + 32 == offsetof(Telemetry<4>, eps));
static_assert(offsetof(Telemetry<4>, qd) + 64 == offsetof(Telemetry<4>, eps));
static_assert(offsetof(Telemetry<4>, tau) == offsetof(Telemetry<4>, eps) + 16 &&
              offsetof(Telemetry<4>, current_A) == offsetof(Telemetry<4>, eps) + 32 &&
              offsetof(Telemetry<4>, duty) == offsetof(Telemetry<4>, eps) + 48);
static_assert(sizeof(control::JointChannel<float>) == 2 * sizeof(float));

// Registers: the feedforward, 1/V_bus, the weight and the bound are register operands (read only),
// which GCC keeps in s0–s6 (where the caller, ComanipLaw::joint_commands, receives them); a joint's
// coefficients in s7–s13 (K_p, K_i T, B, bound, R/(N k_t), k_t N, L), its τ_d and τ_e in s14–s15,
// q̇ then e_V in s24, I in s25, the command without the integral in s26, scratch s27; the results
// ε_τ in s16–s19, τ in s20–s23, the duties in s28–s31, the currents in s24–s27 (after the joints,
// two motors at a time: their coefficients in s7–s12, the counts and then the excesses in s13–s14).
// One joint: J its index, FF its feedforward operand, E/T/D its result registers, IOFF its
// integral's offset, FAIL the label of its out-of-line marking, NEXT where that returns.
#define COMANIP_QUICK_JOINT(J, FF, E, T, D, IOFF, FAIL, NEXT)                                         \
  "vldmia %[k]!, {s7-s13}\n\t"                                                                       \
  "vldr s14, [%[e], #(-16 + 4 * " J ")]\n\t" /* τ_d */                                              \
  "vldr s15, [%[e], #(-32 + 4 * " J ")]\n\t" /* τ_e */                                              \
  "vldr s24, [%[e], #(-64 + 4 * " J ")]\n\t" /* q̇ */                                               \
  "vldr s25, [%[i], #" IOFF "]\n\t"          /* I */                                                \
  "vsub.f32 " E ", s14, s15\n\t"             /* ε = τ_d − τ_e */                                     \
  "vmov.f32 s26, %[" FF "]\n\t"                                                                      \
  "vfms.f32 s26, s9, s24\n\t"                /* ff − B q̇ */                                         \
  "vadd.f32 s26, s26, s14\n\t"               /* + τ_d */                                             \
  "vfma.f32 s26, " E ", s7\n\t"              /* + K_p ε: the command without the integral */         \
  "vfma.f32 s25, " E ", s8\n\t"              /* I + K_i T ε */                                       \
  "vabs.f32 s27, s25\n\t"                                                                            \
  "vcmpe.f32 s27, s10\n\t"                                                                           \
  "vmrs APSR_nzcv, fpscr\n\t"                                                                        \
  "ble 1f\n\t"                               /* |I| ≤ bound (or NaN): as it is */                    \
  "vcmpe.f32 s25, #0\n\t"                                                                            \
  "vmrs APSR_nzcv, fpscr\n\t"                                                                        \
  "ite mi\n\t"                                                                                       \
  "vnegmi.f32 s25, s10\n\t"                                                                          \
  "vmovpl.f32 s25, s10\n"                                                                            \
  "1:\n\t"                                                                                           \
  "vadd.f32 " T ", s26, s25\n\t"             /* τ */                                                 \
  "vmul.f32 s24, s24, s12\n\t"               /* e_V = k_t N q̇ */                                    \
  "vabs.f32 s27, s24\n\t"                                                                            \
  "vfma.f32 s24, s11, " T "\n\t"             /* R/(N k_t) τ + e_V */                                 \
  "vmul.f32 " D ", s24, %[iv]\n\t"           /* d */                                                 \
  "vabs.f32 s26, " T "\n\t"                                                                          \
  "vcmpe.f32 s13, s26\n\t"                                                                           \
  "vmrs APSR_nzcv, fpscr\n\t"                                                                        \
  "bmi " FAIL "f\n\t"                        /* L < |τ| */                                           \
  "vabs.f32 s26, " D "\n\t"                                                                          \
  "vfma.f32 s26, %[w], s27\n\t"              /* |d| + 2^-18 |e_V| / V_bus */                         \
  "vcmpe.f32 %[tb], s26\n\t"                                                                         \
  "vmrs APSR_nzcv, fpscr\n\t"                                                                        \
  "ble " FAIL "f\n\t"                        /* not below the bound (or NaN) */                      \
  "vstr s25, [%[i], #" IOFF "]\n"            /* accepted: the integral */                            \
  NEXT ":\n\t"
// Two motors' currents: their counts (one word of two halfwords at OFFSET) into s13 and s14, both
// motors' coefficients with one VLDM into s7–s12, the amps into OUT0 and OUT1, and limit − |amps|
// of both (s13, s14) moved to two core registers at once and OR-ed into x (COMBINE: the first
// pair sets x).
#define COMANIP_QUICK_CURRENT_PAIR(OFFSET, OUT0, OUT1, COMBINE)                                      \
  "ldr %[a], [%[n], #" OFFSET "]\n\t"                                                                \
  "lsr %[b], %[a], #16\n\t"                                                                          \
  "vmov s13, s14, %[a], %[b]\n\t"                                                                    \
  "vcvt.f32.u16 s13, s13, #0\n\t"                                                                    \
  "vcvt.f32.u32 s14, s14\n\t"                                                                        \
  "vldmia %[k]!, {s7-s12}\n\t"              /* zero, amps per count, limit; twice */                 \
  "vsub.f32 " OUT0 ", s13, s7\n\t"                                                                   \
  "vsub.f32 " OUT1 ", s14, s10\n\t"                                                                  \
  "vmul.f32 " OUT0 ", " OUT0 ", s8\n\t"                                                              \
  "vmul.f32 " OUT1 ", " OUT1 ", s11\n\t"                                                             \
  "vabs.f32 s13, " OUT0 "\n\t"                                                                       \
  "vabs.f32 s14, " OUT1 "\n\t"                                                                       \
  "vsub.f32 s13, s9, s13\n\t"                                                                        \
  "vsub.f32 s14, s12, s14\n\t"                                                                       \
  "vmov %[a], %[b], s13, s14\n\t"                                                                    \
  COMBINE

[[gnu::always_inline]] inline QuickJointResult quick_joint_path(const QuickJointTable<4>& k, const QuickJointScalars& g,
                                                                const std::array<float, 4>& ff,
                                                                std::array<control::JointChannel<float>, 4>& channels,
                                                                const std::array<std::uint16_t, 4>& current_counts,
                                                                Telemetry<4>& t, std::array<float, 4>& duty,
                                                                std::array<float, 4>& slow_ff) {
  const float* walk = &k.joint[0].kp;
  std::uint32_t slow, excess, a, b;
  __asm__(
      "mov %[m], #0\n\t"
      COMANIP_QUICK_JOINT("0", "f0", "s16", "s20", "s28", "0", "20", "30")
      COMANIP_QUICK_JOINT("1", "f1", "s17", "s21", "s29", "8", "21", "31")
      COMANIP_QUICK_JOINT("2", "f2", "s18", "s22", "s30", "16", "22", "32")
      COMANIP_QUICK_JOINT("3", "f3", "s19", "s23", "s31", "24", "23", "33")
      COMANIP_QUICK_CURRENT_PAIR("0", "s24", "s25", "orr %[x], %[a], %[b]\n\t")
      COMANIP_QUICK_CURRENT_PAIR("4", "s26", "s27", "orr %[x], %[x], %[a]\n\t" "orr %[x], %[x], %[b]\n\t")
      "vstmia %[e], {s16-s31}\n\t"  // ε_τ, τ, current_A, duty
      "vstmia %[o], {s28-s31}\n\t"  // the caller's duties
      "b 9f\n"
      // Out of line: a joint that failed the quick test is marked and its feedforward kept for the
      // exact path; nothing else of it is stored.
      "20:\n\t" "orr %[m], %[m], #1\n\t" "vstr %[f0], [%[sf], #0]\n\t" "b 30b\n"
      "21:\n\t" "orr %[m], %[m], #2\n\t" "vstr %[f1], [%[sf], #4]\n\t" "b 31b\n"
      "22:\n\t" "orr %[m], %[m], #4\n\t" "vstr %[f2], [%[sf], #8]\n\t" "b 32b\n"
      "23:\n\t" "orr %[m], %[m], #8\n\t" "vstr %[f3], [%[sf], #12]\n\t" "b 33b\n"
      "9:"
      : [k] "+r"(walk), [m] "=&r"(slow), [x] "=&r"(excess), [a] "=&r"(a), [b] "=&r"(b),
        "=m"(*reinterpret_cast<float(*)[16]>(&t.eps[0])), "=m"(duty), "+m"(channels), "+m"(slow_ff)
      : [e] "r"(&t.eps[0]), [o] "r"(duty.data()), [i] "r"(channels[0].integral_storage()),
        [n] "r"(current_counts.data()), [sf] "r"(slow_ff.data()), [f0] "t"(ff[0]), [f1] "t"(ff[1]), [f2] "t"(ff[2]), [f3] "t"(ff[3]),
        [iv] "t"(g.inv_bus_V), [w] "t"(g.emf_weight), [tb] "t"(g.duty_test_bound),
        "m"(k), "m"(*reinterpret_cast<const float(*)[16]>(&t.qd[0])), "m"(current_counts)
      : "cc", "s7", "s8", "s9", "s10", "s11", "s12", "s13", "s14", "s15", "s16", "s17", "s18", "s19", "s20",
        "s21", "s22", "s23", "s24", "s25", "s26", "s27", "s28", "s29", "s30", "s31");
  return {slow, excess};
}
#undef COMANIP_QUICK_CURRENT_PAIR
#undef COMANIP_QUICK_JOINT
#else
inline QuickJointResult quick_joint_path(const QuickJointTable<4>& k, const QuickJointScalars& g, const std::array<float, 4>& ff,
                                         std::array<control::JointChannel<float>, 4>& channels,
                                         const std::array<std::uint16_t, 4>& current_counts, Telemetry<4>& t,
                                         std::array<float, 4>& duty, std::array<float, 4>& slow_ff) {
  return quick_joint_path_reference<4>(k, g, ff, channels, current_counts, t, duty, slow_ff);
}
#endif

}  // namespace comanip::law
