// read_folded (the control step's sensor chain, folded at stage time) against read_wrench, with a
// dense calibration, a turned sensor, an off-centre carried mass, a tilted gravity and counts
// across the range; the saturation flag against gauge_saturated at and around both rails.
#include <gtest/gtest.h>

#include <cmath>

#include "firmware/math/geometry.hpp"
#include "firmware/sensing/ft_sensor.hpp"

using namespace comanip::sensing;

namespace {

FtSensorConfig dense_sensor() {
  FtSensorConfig c;
  Mat6f C;
  C << 12.1f, 0.6f, -0.4f, 0.2f, 0.0f, -0.5f,  //
      -0.5f, 12.0f, 0.7f, 0.0f, -0.2f, 0.4f,    //
      0.2f, -0.6f, 12.2f, 0.5f, 0.4f, 0.0f,     //
      0.0f, 0.002f, -0.001f, 0.073f, 0.006f, -0.001f,  //
      0.002f, 0.0f, 0.003f, -0.004f, 0.072f, 0.001f,   //
      -0.001f, 0.003f, 0.0f, 0.001f, -0.002f, 0.074f;
  c.calibration = C;
  c.bias_V << 1.64f, 1.66f, 1.651f, 1.648f, 1.653f, 1.647f;
  c.carried_mass_kg = 0.07f;
  c.carried_com_m = Vec3f(0.01f, -0.02f, -0.11f);
  return c;
}

}  // namespace

TEST(FoldedSensor, AgreesWithReadWrench) {
  const FtSensorConfig c = dense_sensor();
  const Mat3f S = comanip::math::rot_x(0.3f) * comanip::math::rot_z(-0.8f);
  const FoldedSensor f = fold_sensor(c, S);
  const Vec3f g(0.5f, -0.3f, -9.79f);
  for (const float yaw : {-0.6f, 0.1f, 2.0f}) {
    const Mat3f R_ins = comanip::math::rot_z(yaw) * comanip::math::rot_x(0.9f + yaw);
    const Vec3f g_ins = R_ins.transpose() * g;
    for (const GaugeCounts& n : {GaugeCounts{2048, 2047, 2050, 2040, 2060, 2049},
                                 GaugeCounts{100, 3900, 2500, 1500, 3000, 2048},
                                 GaugeCounts{3000, 1000, 2100, 2300, 1800, 2600}}) {
      const FtReading expected = read_wrench(c, n, R_ins * S, g);
      const FtReading got = read_folded(f, n, R_ins, g_ins);
      EXPECT_EQ(got.saturated, expected.saturated);
      for (int i = 0; i < 6; ++i) {
        // float rounding of a sum of terms of up to ~20 N (forces) and ~0.12 N·m (moments)
        const double tol = i < 3 ? 2e-5 : 2e-7;
        EXPECT_NEAR(static_cast<double>(got.wrench_r(i)), static_cast<double>(expected.wrench_r(i)),
                    tol + 1e-5 * std::fabs(static_cast<double>(expected.wrench_r(i))))
            << i;
      }
    }
  }
}

TEST(FoldedSensor, SaturationAtBothRails) {
  FtSensorConfig c = dense_sensor();
  const FoldedSensor f = fold_sensor(c, Mat3f::Identity());
  const Vec3f g_ins(0.0f, 0.0f, -9.81f);
  for (const std::uint16_t v : {std::uint16_t{0}, std::uint16_t{7}, std::uint16_t{8}, std::uint16_t{9},
                                std::uint16_t{2048}, std::uint16_t{4086}, std::uint16_t{4087},
                                std::uint16_t{4088}, std::uint16_t{4095}}) {
    for (std::size_t i = 0; i < 6; ++i) {
      GaugeCounts n{2048, 2048, 2048, 2048, 2048, 2048};
      n[i] = v;
      EXPECT_EQ(read_folded(f, n, Mat3f::Identity(), g_ins).saturated, gauge_saturated(c, n)) << v;
    }
  }
}

// The step's kernel (on the Cortex-M4F a VLDM-per-row assembly routine, elsewhere the reference
// itself) against the reference form: the same products in the same order, so equal up to the
// target compiler's own contraction of the reference (a few ulp at most).
TEST(FoldedSensor, KernelAgreesWithReference) {
  float G[6][9];
  for (int r = 0; r < 6; ++r)
    for (int j = 0; j < 9; ++j) G[r][j] = 0.01f * static_cast<float>((r * 9 + j) % 13) - 0.05f + (r == j ? 1.0f : 0.0f);
  const Mat3f R = comanip::math::rot_z(0.7f) * comanip::math::rot_x(-1.1f);
  for (const float scale : {1.0f, -37.5f, 1e-3f}) {
    float x[9];
    for (int j = 0; j < 9; ++j) x[j] = scale * (static_cast<float>(j) - 3.7f);
    float got[6], expected[6];
    folded_wrench(G, x, R, got);
    folded_wrench_reference(G, x, R, expected);
    for (int i = 0; i < 6; ++i) {
      // a few ulp of the sum of |terms| (≤ 150 |scale| here)
      EXPECT_NEAR(static_cast<double>(got[i]), static_cast<double>(expected[i]),
                  1.5e-4 * std::fabs(static_cast<double>(scale)))
          << i;
    }
  }
}

// The control step's two-sensor form (on the Cortex-M4F one assembly block a sensor that also
// converts the counts and tests the rails two gauges at a time) against read_folded on each sensor:
// the same bits, and the saturation flag for every gauge position at and around both rails,
// on either sensor alone.
TEST(FoldedSensor, PairAgreesWithReadFoldedBitForBit) {
  FtSensorConfig c1 = dense_sensor();
  FtSensorConfig c2 = dense_sensor();
  c2.calibration(0, 1) = -0.9f;
  c2.bias_V(3) = 1.62f;
  c2.carried_mass_kg = 0.08f;
  c2.rail_margin_counts = 300;  // first_ok = 301: a low byte of 45 and a high byte of 1
  const FoldedSensor f1 = fold_sensor(c1, comanip::math::rot_x(0.3f) * comanip::math::rot_z(-0.8f));
  const FoldedSensor f2 = fold_sensor(c2, comanip::math::rot_z(1.2f) * comanip::math::rot_x(-0.5f));
  const Vec3f g(0.5f, -0.3f, -9.79f);
  const Mat3f R_ins = comanip::math::rot_z(0.4f) * comanip::math::rot_x(1.3f);
  const Vec3f g_ins = R_ins.transpose() * g;
  const auto check = [&](const GaugeCounts& n1, const GaugeCounts& n2) {
    float w1[6], w2[6];
    const FoldedPairSaturation sat = read_folded_pair(f1, n1, f2, n2, R_ins, g_ins, w1, w2);
    const FtReading r1 = read_folded(f1, n1, R_ins, g_ins);
    const FtReading r2 = read_folded(f2, n2, R_ins, g_ins);
    EXPECT_EQ(sat.sensor1 != 0u, r1.saturated);
    EXPECT_EQ(sat.sensor2 != 0u, r2.saturated);
    for (int i = 0; i < 6; ++i) {
      EXPECT_EQ(w1[i], r1.wrench_r(i)) << i;
      EXPECT_EQ(w2[i], r2.wrench_r(i)) << i;
    }
  };
  check(GaugeCounts{2048, 2047, 2050, 2040, 2060, 2049}, GaugeCounts{100, 3900, 2500, 1500, 3000, 2048});
  check(GaugeCounts{3000, 1000, 2100, 2300, 1800, 2600}, GaugeCounts{2048, 2048, 2048, 2048, 2048, 2048});
  check(GaugeCounts{0, 65535, 4095, 1, 65000, 9}, GaugeCounts{65535, 0, 301, 300, 3794, 3795});
  for (const std::uint16_t v : {std::uint16_t{0}, std::uint16_t{7}, std::uint16_t{8}, std::uint16_t{9},
                                std::uint16_t{300}, std::uint16_t{301}, std::uint16_t{2048},
                                std::uint16_t{3794}, std::uint16_t{3795}, std::uint16_t{4086},
                                std::uint16_t{4087}, std::uint16_t{4088}, std::uint16_t{4095},
                                std::uint16_t{40000}, std::uint16_t{65535}}) {
    for (std::size_t i = 0; i < 6; ++i) {
      GaugeCounts n{2048, 2048, 2048, 2048, 2048, 2048};
      n[i] = v;
      check(n, GaugeCounts{2048, 2048, 2048, 2048, 2048, 2048});
      check(GaugeCounts{2048, 2048, 2048, 2048, 2048, 2048}, n);
    }
  }
}
