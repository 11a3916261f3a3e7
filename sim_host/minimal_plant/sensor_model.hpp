#pragma once
// What a 6-axis F/T sensor puts on its ADC for a physical wrench: the inverse of the firmware's
// pipeline, written from the physics (the sensor feels the external wrench plus its carried body's
// weight; its gauges give C⁻¹ of that; the ADC adds the bias, quantises and clips at the rails).
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <cstdint>

#include "firmware/sensing/ft_sensor.hpp"

namespace comanip::sim {

struct SensorTruth {
  sensing::Mat6f calibration;  // the physical sensor's (the firmware holds its own copy)
  sensing::Vec6f bias_V;
  float volts_per_count;
  float carried_mass_kg;
  sensing::Vec3f carried_com_m;
  std::uint16_t full_scale_counts = 4095;
};

// external_at_Oi_r: the world's wrench on the carried body at O_i, in F_r. R: F_i in F_r.
inline sensing::GaugeCounts sensor_counts(const SensorTruth& s, const Eigen::Matrix<double, 6, 1>& external_at_Oi_r,
                                          const Eigen::Matrix3d& R, const Eigen::Vector3d& gravity_r) {
  const Eigen::Vector3d g_i = R.transpose() * gravity_r;
  const Eigen::Vector3d weight_f = static_cast<double>(s.carried_mass_kg) * g_i;
  Eigen::Matrix<double, 6, 1> w_i;
  w_i.head<3>() = R.transpose() * external_at_Oi_r.head<3>() + weight_f;
  w_i.tail<3>() = R.transpose() * external_at_Oi_r.tail<3>() + s.carried_com_m.cast<double>().cross(weight_f);
  const Eigen::Matrix<double, 6, 1> volts =
      s.calibration.cast<double>().fullPivLu().solve(w_i) + s.bias_V.cast<double>();
  sensing::GaugeCounts counts{};
  for (int k = 0; k < 6; ++k) {
    const double c = std::round(volts(k) / static_cast<double>(s.volts_per_count));
    counts[static_cast<std::size_t>(k)] =
        static_cast<std::uint16_t>(std::clamp(c, 0.0, static_cast<double>(s.full_scale_counts)));
  }
  return counts;
}

}  // namespace comanip::sim
