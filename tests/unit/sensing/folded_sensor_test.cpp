// read_folded (the control step's sensor chain, folded at stage time, in the instrument frame)
// against read_wrench (in F_r) rotated back by R_ins, with a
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
      const FoldedReading folded = read_folded(f, n, g_ins);
      EXPECT_EQ(folded.saturated, expected.saturated);
      Vec6f got;
      got << R_ins * folded.wrench_ins.head<3>(), R_ins * folded.wrench_ins.tail<3>();
      for (int i = 0; i < 6; ++i) {
        // float rounding of a sum of terms of up to ~20 N (forces) and ~0.12 N·m (moments)
        const double tol = i < 3 ? 2e-5 : 2e-7;
        EXPECT_NEAR(static_cast<double>(got(i)), static_cast<double>(expected.wrench_r(i)),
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
      EXPECT_EQ(read_folded(f, n, g_ins).saturated, gauge_saturated(c, n)) << v;
    }
  }
}

// The saturation flag of read_folded against gauge_saturated (the general form's test) for every
// gauge position, at and around both rails, with a margin whose first_ok (301) is not a byte.
TEST(FoldedSensor, SaturationOfEveryGaugeAgreesWithGaugeSaturated) {
  FtSensorConfig c = dense_sensor();
  c.rail_margin_counts = 300;
  const FoldedSensor f = fold_sensor(c, comanip::math::rot_z(1.2f) * comanip::math::rot_x(-0.5f));
  const Mat3f R_ins = comanip::math::rot_z(0.4f) * comanip::math::rot_x(1.3f);
  const Vec3f g_ins = R_ins.transpose() * Vec3f(0.5f, -0.3f, -9.79f);
  int saturated_seen = 0;
  for (const std::uint16_t v : {std::uint16_t{0}, std::uint16_t{7}, std::uint16_t{8}, std::uint16_t{9},
                                std::uint16_t{300}, std::uint16_t{301}, std::uint16_t{2048},
                                std::uint16_t{3794}, std::uint16_t{3795}, std::uint16_t{4086},
                                std::uint16_t{4087}, std::uint16_t{4088}, std::uint16_t{4095},
                                std::uint16_t{40000}, std::uint16_t{65535}}) {
    for (std::size_t i = 0; i < 6; ++i) {
      GaugeCounts n{2048, 2048, 2048, 2048, 2048, 2048};
      n[i] = v;
      const bool expected = gauge_saturated(c, n);
      EXPECT_EQ(read_folded(f, n, g_ins).saturated, expected) << v << " at gauge " << i;
      saturated_seen += expected ? 1 : 0;
    }
  }
  // 0..300 and 3795.. are saturated: 12 of the 15 values, at each of the 6 gauges.
  EXPECT_EQ(saturated_seen, 6 * 12);
}
