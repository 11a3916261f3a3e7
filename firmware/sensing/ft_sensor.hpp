#pragma once
// One 6-axis force/torque sensor, from raw ADC counts to the external wrench in F_r (DESIGN.md §2
// step 1): counts → volts → minus bias (tare) → 6×6 calibration → wrench at O_i in F_i → minus the
// weight of what the sensor carries, rotated with the pose → rotated into F_r.
//
// Sign convention: the calibrated reading is the wrench that the world applies on the sensor's tool
// side (the carried body) at O_i. For sensor 1 that is −w_e (organ on instrument, at O1); for
// sensor 2 it is −w_s (surgeon on instrument, at O2). A static carried body of mass m with centre
// of mass c (in F_i, from O_i) adds its weight [m g_i; c × m g_i], g_i = R_iᵀ g, which is removed.
#include <Eigen/Core>
#include <array>
#include <cstddef>
#include <cstdint>

#include "firmware/math/geometry.hpp"
#include "firmware/math/vfp_kernels.hpp"

namespace comanip::sensing {

using Vec3f = math::Vec3<float>;
using Vec6f = math::Vec6<float>;
using Mat3f = math::Mat3<float>;
using Mat6f = math::Mat6<float>;

using GaugeCounts = std::array<std::uint16_t, 6>;

struct FtSensorConfig {
  // Gauge volts (bias removed) → [f; m] at O_i in F_i, N and N·m.
  Mat6f calibration = Mat6f::Identity();
  // ADC scale referred to the gauge (ADC reference over full scale, divided by the amplifier gain).
  float volts_per_count = 3.3f / 4096.0f;
  // Per-gauge offset in volts, set by the tare (includes the ADC's mid-rail offset).
  Vec6f bias_V = Vec6f::Constant(1.65f);
  // What the sensor carries between itself and the contact point.
  float carried_mass_kg = 0.0f;
  Vec3f carried_com_m = Vec3f::Zero();  // in F_i, from O_i
  // A gauge within this many counts of either rail is saturated (or its cable is off).
  std::uint16_t adc_full_scale_counts = 4095;
  std::uint16_t rail_margin_counts = 8;
};

struct FtReading {
  Vec6f wrench_r;   // external wrench on the instrument at O_i, in F_r
  bool saturated;   // a gauge at a rail: the wrench is not to be trusted
};

// The carried body's weight as the sensor sees it, in F_i at O_i.
inline Vec6f carried_weight_wrench(const FtSensorConfig& c, const Mat3f& R_sensor,
                                   const Vec3f& gravity_r) {
  const Vec3f f = c.carried_mass_kg * (R_sensor.transpose() * gravity_r);
  Vec6f w;
  w << f, c.carried_com_m.cross(f);
  return w;
}

inline bool gauge_saturated(const FtSensorConfig& c, const GaugeCounts& counts) {
  for (const std::uint16_t n : counts) {
    if (n <= c.rail_margin_counts ||
        n >= static_cast<std::uint16_t>(c.adc_full_scale_counts - c.rail_margin_counts)) {
      return true;
    }
  }
  return false;
}

inline Vec6f gauge_volts(const FtSensorConfig& c, const GaugeCounts& counts) {
  Vec6f v;
  for (int i = 0; i < 6; ++i) v(i) = static_cast<float>(counts[static_cast<std::size_t>(i)]) * c.volts_per_count;
  return v;
}

inline FtReading read_wrench(const FtSensorConfig& c, const GaugeCounts& counts,
                             const Mat3f& R_sensor, const Vec3f& gravity_r) {
  const Vec6f w_sensor = c.calibration * (gauge_volts(c, counts) - c.bias_V) -
                         carried_weight_wrench(c, R_sensor, gravity_r);
  return {math::rotate_wrench(R_sensor, w_sensor), gauge_saturated(c, counts)};
}

// ---- the control step's form of read_wrench (docs/target-benchmarks.md) ----------------------
// read_wrench() with everything that does not depend on the sample folded in when a parameter set
// is staged. For sensor i with F_i = R_ins S (S: the sensor in the instrument frame) and
// k = volts_per_count, the wrench in the instrument frame is
//   w_ins = diag(S, S) [C (k n − b) − W_i(Sᵀ g_ins)],   g_ins = R_insᵀ g,
// where W_i(g_i) = [m g_i; c × m g_i] is linear in g_i. So
//   w_ins = A (n − b/k) − B g_ins,  A = diag(S, S) C k (6×6),  B = diag(S, S) [m Sᵀ; m [c]× Sᵀ] (6×3),
// one 6×9 multiply-accumulate on the centred counts (n − b/k: no cancellation of large terms, the
// same accuracy as the volts form) and g_ins, shared by both sensors, then R_ins on the two
// 3-vectors. The saturation test is one unsigned comparison a gauge.
struct FoldedSensor {
  float gain[6][9];          // [A | −B], row-major
  float bias_counts[6];      // b / k
  std::uint32_t first_ok;    // rail_margin + 1: counts − first_ok wraps below the lower rail band
  std::uint32_t ok_width;    // full_scale − 2 rail_margin − 1: the gauge is fine iff counts − first_ok < ok_width
  // first_ok and ok_width in both halves of a word, for read_folded_pair's two-gauges-at-a-time test.
  std::uint32_t first_ok_x2;
  std::uint32_t ok_width_x2;
  // gain and bias_counts again, in the order read_folded_pair reads them on the Cortex-M4F (by
  // columns, so that it needs only s0–s15): for each gauge pair p = 0, 1, 2, column 2p of gain,
  // b_2p, b_2p+1, column 2p + 1; then columns 6, 7, 8 (those of g_ins).
  float pair_stream[3 * 14 + 3 * 6];
};

inline FoldedSensor fold_sensor(const FtSensorConfig& c, const Mat3f& sensor_in_instrument) {
  FoldedSensor f{};
  Mat6f rot = Mat6f::Zero();
  rot.topLeftCorner<3, 3>() = sensor_in_instrument;
  rot.bottomRightCorner<3, 3>() = sensor_in_instrument;
  const Mat6f A = rot * c.calibration * c.volts_per_count;
  Eigen::Matrix<float, 6, 3> W;
  W.topRows<3>() = c.carried_mass_kg * sensor_in_instrument.transpose();
  W.bottomRows<3>() = c.carried_mass_kg * (math::skew(c.carried_com_m) * sensor_in_instrument.transpose());
  const Eigen::Matrix<float, 6, 3> B = rot * W;
  for (int r = 0; r < 6; ++r) {
    const auto i = static_cast<std::size_t>(r);
    for (int j = 0; j < 6; ++j) f.gain[i][static_cast<std::size_t>(j)] = A(r, j);
    for (int j = 0; j < 3; ++j) f.gain[i][static_cast<std::size_t>(6 + j)] = -B(r, j);
    f.bias_counts[i] = c.bias_V(r) / c.volts_per_count;
  }
  f.first_ok = static_cast<std::uint32_t>(c.rail_margin_counts) + 1u;
  f.ok_width = static_cast<std::uint32_t>(c.adc_full_scale_counts) - 2u * c.rail_margin_counts - 1u;
  f.first_ok_x2 = (f.first_ok & 0xffffu) * 0x10001u;
  f.ok_width_x2 = (f.ok_width & 0xffffu) * 0x10001u;
  std::size_t k = 0;
  const auto column = [&f, &k](std::size_t j) {
    for (std::size_t r = 0; r < 6; ++r) f.pair_stream[k++] = f.gain[r][j];
  };
  for (std::size_t p = 0; p < 3; ++p) {
    column(2 * p);
    f.pair_stream[k++] = f.bias_counts[2 * p];
    f.pair_stream[k++] = f.bias_counts[2 * p + 1];
    column(2 * p + 1);
  }
  for (std::size_t j = 6; j < 9; ++j) column(j);
  return f;
}

// The folded chain's arithmetic: w = G x (G = [A | −B], 6×9 row-major, x = [n − b/k; g_ins]), then
// w_r = [R_ins w_f; R_ins w_m]. The reference form, in this order: each row a multiply and eight
// multiply-adds in column order, each rotated component R(r,0) w0 + R(r,1) w1 + R(r,2) w2.
inline void folded_wrench_reference(const float (&G)[6][9], const float (&x)[9], const Mat3f& R, float* w_r) {
  float w[6];
  for (std::size_t r = 0; r < 6; ++r) {
    float acc = G[r][0] * x[0];
    for (std::size_t j = 1; j < 9; ++j) acc += G[r][j] * x[j];
    w[r] = acc;
  }
  for (int r = 0; r < 3; ++r) {
    w_r[r] = R(r, 0) * w[0] + R(r, 1) * w[1] + R(r, 2) * w[2];
    w_r[3 + r] = R(r, 0) * w[3] + R(r, 1) * w[4] + R(r, 2) * w[5];
  }
}

// The same on the Cortex-M4F's FPU, written out: the C form costs a VLDR per coefficient (GCC
// does not merge them), this loads each row of G, x and R_ins with one VLDM (9 registers each):
// 6 + 2 loads instead of 63, the same multiplies and fused multiply-adds in the same order as the
// reference compiled for the target (tests/unit/sensing/folded_sensor_test.cpp compares the two
// on the target). x in s16–s24, a row in s0–s8, w in s9–s14, then R_ins in s0–s8 and w_r in s16–s21.
#if defined(COMANIP_VFP_KERNELS)
#define COMANIP_FOLDED_WRENCH_VFP 1
[[gnu::always_inline]] inline void folded_wrench(const float (&G)[6][9], const float (&x)[9], const Mat3f& R,
                                                float* w_r) {
  const float* g = &G[0][0];
#define COMANIP_FOLDED_ROW(acc)                                                          \
  "vldmia %[g]!, {s0-s8}\n\t"                                                            \
  "vmul.f32 " acc ", s0, s16\n\t" "vfma.f32 " acc ", s1, s17\n\t" "vfma.f32 " acc ", s2, s18\n\t" \
  "vfma.f32 " acc ", s3, s19\n\t" "vfma.f32 " acc ", s4, s20\n\t" "vfma.f32 " acc ", s5, s21\n\t" \
  "vfma.f32 " acc ", s6, s22\n\t" "vfma.f32 " acc ", s7, s23\n\t" "vfma.f32 " acc ", s8, s24\n\t"
  __asm__(
      "vldmia %[x], {s16-s24}\n\t"
      COMANIP_FOLDED_ROW("s9") COMANIP_FOLDED_ROW("s10") COMANIP_FOLDED_ROW("s11")
      COMANIP_FOLDED_ROW("s12") COMANIP_FOLDED_ROW("s13") COMANIP_FOLDED_ROW("s14")
      // R column-major: s0 s3 s6 / s1 s4 s7 / s2 s5 s8 are its rows.
      "vldmia %[R], {s0-s8}\n\t"
      "vmul.f32 s16, s0, s9\n\t"  "vfma.f32 s16, s3, s10\n\t" "vfma.f32 s16, s6, s11\n\t"
      "vmul.f32 s17, s1, s9\n\t"  "vfma.f32 s17, s4, s10\n\t" "vfma.f32 s17, s7, s11\n\t"
      "vmul.f32 s18, s2, s9\n\t"  "vfma.f32 s18, s5, s10\n\t" "vfma.f32 s18, s8, s11\n\t"
      "vmul.f32 s19, s0, s12\n\t" "vfma.f32 s19, s3, s13\n\t" "vfma.f32 s19, s6, s14\n\t"
      "vmul.f32 s20, s1, s12\n\t" "vfma.f32 s20, s4, s13\n\t" "vfma.f32 s20, s7, s14\n\t"
      "vmul.f32 s21, s2, s12\n\t" "vfma.f32 s21, s5, s13\n\t" "vfma.f32 s21, s8, s14\n\t"
      "vstmia %[w], {s16-s21}"
      : [g] "+r"(g), "=m"(*reinterpret_cast<float(*)[6]>(w_r))
      : [x] "r"(&x[0]), [R] "r"(R.data()), [w] "r"(w_r), "m"(G), "m"(x),
        "m"(*reinterpret_cast<const float(*)[9]>(R.data()))
      : "s0", "s1", "s2", "s3", "s4", "s5", "s6", "s7", "s8", "s9", "s10", "s11", "s12", "s13", "s14",
        "s15", "s16", "s17", "s18", "s19", "s20", "s21", "s22", "s23", "s24");
#undef COMANIP_FOLDED_ROW
}
#else
inline void folded_wrench(const float (&G)[6][9], const float (&x)[9], const Mat3f& R, float* w_r) {
  folded_wrench_reference(G, x, R, w_r);
}
#endif

// The external wrench at O_i in F_r and the saturation flag, as read_wrench(c, counts,
// R_ins S, g) gives them up to float rounding; gravity_ins = R_insᵀ g.
[[gnu::noinline]] inline FtReading read_folded(const FoldedSensor& f, const GaugeCounts& counts, const Mat3f& R_ins,
                             const Vec3f& gravity_ins) {
  float x[9];
  std::uint32_t saturated = 0;
#pragma GCC unroll 6
  for (std::size_t i = 0; i < 6; ++i) {
    const std::uint32_t n = counts[i];
    saturated |= static_cast<std::uint32_t>(n - f.first_ok >= f.ok_width);
    x[i] = static_cast<float>(n) - f.bias_counts[i];
  }
  x[6] = gravity_ins(0);
  x[7] = gravity_ins(1);
  x[8] = gravity_ins(2);
  FtReading out;
  folded_wrench(f.gain, x, R_ins, out.wrench_r.data());
  out.saturated = saturated != 0;
  return out;
}

// Both sensors of the control step: read_folded(f1, n1, R_ins, g_ins) into w1 and read_folded(f2,
// n2, R_ins, g_ins) into w2, the same bits (tests/unit/sensing/folded_sensor_test.cpp); the return
// values are nonzero where read_folded's `saturated` is true. On the Cortex-M4F one assembly block
// a sensor (docs/target-benchmarks.md) that computes folded_wrench's sums by columns of G in
// s0–s15 only, takes g_ins and R_ins in registers (no store and reload of them or of the pose
// around it), centres each gauge pair just before its columns, loads the six counts as three
// words and converts the low gauge of each with VCVT.F32.U16 (which reads the register's low 16
// bits) and the high one after a shift, and tests the rails two gauges at a time with USUB16/SEL:
// with d = n − first_ok modulo 2^16, a gauge is saturated iff d ≥ ok_width, the 32-bit test of
// read_folded for a validated sensor (2 rail_margin < full_scale ≤ 65535: a count below first_ok
// wraps to d ≥ 65535 − rail_margin ≥ ok_width in 16 bits as in 32).
struct FoldedPairSaturation {
  std::uint32_t sensor1, sensor2;  // nonzero: a gauge of that sensor at a rail
};
#if defined(COMANIP_FOLDED_WRENCH_VFP)
[[gnu::always_inline]] inline FoldedPairSaturation read_folded_pair(const FoldedSensor& f1, const GaugeCounts& n1,
                                                                    const FoldedSensor& f2, const GaugeCounts& n2,
                                                                    const Mat3f& R_ins, const Vec3f& gravity_ins,
                                                                    float* w1, float* w2) {
  // Per sensor, by columns of G (f.pair_stream): the six row sums in s0–s5, a column in s8–s13
  // (one VLDM of six; a gauge pair's two biases come with the first column, in s14–s15), the
  // pair's centred counts in s6–s7; then R_ins by columns into s8–s13 and the store. Each row's
  // sum is folded_wrench's (a multiply, then eight multiply-adds in column order), each rotated
  // component too (R(r,0) w0, + R(r,1) w1, + R(r,2) w2): the same operations in the same order,
  // so the same bits. Only s0–s15 are used: g_ins and R_ins come in as register operands (GCC
  // keeps them in s16–s31 for both sensors, as it does the pose around them, instead of storing
  // them for the block and reloading its own values after it).
#define COMANIP_FOLDED_GAUGE_PAIR(offset)                                                          \
  "ldr %[c], [%[n], #" offset "]\n\t"                                                            \
  "usub16 %[t], %[c], %[a]\n\t"                                                                 \
  "usub16 %[t], %[t], %[b]\n\t" /* GE set for a half ≥ ok_width */                             \
  "sel %[s], %[a], %[s]\n\t"    /* a saturated half takes first_ok (≥ 1): nonzero */            \
  "lsr %[t], %[c], #16\n\t"                                                                     \
  "vmov s6, s7, %[c], %[t]\n\t"                                                                 \
  "vldmia %[g]!, {s8-s15}\n\t" /* column 2p, b_2p, b_2p+1 */                                  \
  "vcvt.f32.u16 s6, s6, #0\n\t" "vcvt.f32.u32 s7, s7\n\t"                                        \
  "vsub.f32 s6, s6, s14\n\t" "vsub.f32 s7, s7, s15\n\t"
#define COMANIP_FOLDED_COLUMN(first, x)                                                   \
  first " s0, s8, " x "\n\t" first " s1, s9, " x "\n\t" first " s2, s10, " x "\n\t"         \
  first " s3, s11, " x "\n\t" first " s4, s12, " x "\n\t" first " s5, s13, " x "\n\t"
#define COMANIP_FOLDED_NEXT_COLUMN(x) "vldmia %[g]!, {s8-s13}\n\t" COMANIP_FOLDED_COLUMN("vfma.f32", x)
#define COMANIP_FOLDED_ROTATED(out, r0, r1, r2, w0, w1, w2)                                       \
  "vmul.f32 " out ", %[" r0 "], " w0 "\n\t" "vfma.f32 " out ", %[" r1 "], " w1 "\n\t"           \
  "vfma.f32 " out ", %[" r2 "], " w2 "\n\t"
#define COMANIP_FOLDED_SENSOR(SENSOR, COUNTS, OUT, SAT)                                                      \
  do {                                                                                                \
    const float* g = &(SENSOR).pair_stream[0];                                                            \
    std::uint32_t a, b, c, t;                                                                         \
    __asm__(                                                                                          \
        "ldrd %[a], %[b], [%[g], %[pk]]\n\t"                                                      \
        "mov %[s], #0\n\t"                                                                         \
        COMANIP_FOLDED_GAUGE_PAIR("0") COMANIP_FOLDED_COLUMN("vmul.f32", "s6")                      \
        COMANIP_FOLDED_NEXT_COLUMN("s7")                                                           \
        COMANIP_FOLDED_GAUGE_PAIR("4") COMANIP_FOLDED_COLUMN("vfma.f32", "s6")                      \
        COMANIP_FOLDED_NEXT_COLUMN("s7")                                                           \
        COMANIP_FOLDED_GAUGE_PAIR("8") COMANIP_FOLDED_COLUMN("vfma.f32", "s6")                      \
        COMANIP_FOLDED_NEXT_COLUMN("s7")                                                           \
        COMANIP_FOLDED_NEXT_COLUMN("%[g0]") COMANIP_FOLDED_NEXT_COLUMN("%[g1]")                      \
        COMANIP_FOLDED_NEXT_COLUMN("%[g2]")                                                        \
        COMANIP_FOLDED_ROTATED("s8", "r00", "r01", "r02", "s0", "s1", "s2")                        \
        COMANIP_FOLDED_ROTATED("s9", "r10", "r11", "r12", "s0", "s1", "s2")                        \
        COMANIP_FOLDED_ROTATED("s10", "r20", "r21", "r22", "s0", "s1", "s2")                       \
        COMANIP_FOLDED_ROTATED("s11", "r00", "r01", "r02", "s3", "s4", "s5")                       \
        COMANIP_FOLDED_ROTATED("s12", "r10", "r11", "r12", "s3", "s4", "s5")                       \
        COMANIP_FOLDED_ROTATED("s13", "r20", "r21", "r22", "s3", "s4", "s5")                       \
        "vstmia %[w], {s8-s13}"                                                                      \
        : [g] "+r"(g), [s] "=&r"(SAT), [a] "=&r"(a), [b] "=&r"(b), [c] "=&r"(c), [t] "=&r"(t),      \
          "=m"(*reinterpret_cast<float(*)[6]>(OUT))                                                    \
        : [n] "r"((COUNTS).data()), [w] "r"(OUT),                                                    \
          [pk] "i"(static_cast<int>(offsetof(FoldedSensor, first_ok_x2)) -                             \
                   static_cast<int>(offsetof(FoldedSensor, pair_stream))),                           \
          [g0] "t"(gravity_ins(0)), [g1] "t"(gravity_ins(1)), [g2] "t"(gravity_ins(2)),              \
          [r00] "t"(R_ins(0, 0)), [r01] "t"(R_ins(0, 1)), [r02] "t"(R_ins(0, 2)),                    \
          [r10] "t"(R_ins(1, 0)), [r11] "t"(R_ins(1, 1)), [r12] "t"(R_ins(1, 2)),                    \
          [r20] "t"(R_ins(2, 0)), [r21] "t"(R_ins(2, 1)), [r22] "t"(R_ins(2, 2)),                    \
          "m"(SENSOR), "m"(COUNTS)                                                                    \
        : "cc", "s0", "s1", "s2", "s3", "s4", "s5", "s6", "s7", "s8", "s9", "s10", "s11", "s12",      \
          "s13", "s14", "s15");                                                                       \
  } while (false)
  FoldedPairSaturation sat;
  COMANIP_FOLDED_SENSOR(f1, n1, w1, sat.sensor1);
  COMANIP_FOLDED_SENSOR(f2, n2, w2, sat.sensor2);
  return sat;
}
#undef COMANIP_FOLDED_SENSOR
#undef COMANIP_FOLDED_ROTATED
#undef COMANIP_FOLDED_NEXT_COLUMN
#undef COMANIP_FOLDED_COLUMN
#undef COMANIP_FOLDED_GAUGE_PAIR
#else
inline FoldedPairSaturation read_folded_pair(const FoldedSensor& f1, const GaugeCounts& n1, const FoldedSensor& f2,
                                             const GaugeCounts& n2, const Mat3f& R_ins, const Vec3f& gravity_ins,
                                             float* w1, float* w2) {
  const FtReading r1 = read_folded(f1, n1, R_ins, gravity_ins);
  const FtReading r2 = read_folded(f2, n2, R_ins, gravity_ins);
  for (int i = 0; i < 6; ++i) {
    w1[i] = r1.wrench_r(i);
    w2[i] = r2.wrench_r(i);
  }
  return {r1.saturated ? 1u : 0u, r2.saturated ? 1u : 0u};
}
#endif

}  // namespace comanip::sensing
