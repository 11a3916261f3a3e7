#pragma once
// Tare: the gauge bias that makes an unloaded sensor read exactly its carried weight in the pose
// the tare is taken in. A bias alone (the usual "zero") would also cancel the weight, but only in
// that pose: once the instrument turns, the weight's direction in F_i changes and a zeroed sensor
// reports a phantom wrench. Solving C·(V − b) = weight(q_tare) for b keeps the weight model in
// charge of the pose dependence. Runs outside the interrupt (a 6×6 solve).
#include <cmath>

#include <Eigen/LU>

#include "firmware/sensing/ft_sensor.hpp"

namespace comanip::sensing {

// A calibration matrix C with |det C| below this cannot be inverted, so it cannot be tared against
// (law::validate refuses such a sensor): the reference sensor's (law::reference_rcm_params,
// 12 N/V and 0.073 N·m/V) is ≈ 0.7. Partial pivoting (Eigen's own route to the determinant of a
// 6×6) makes a matrix with a zero row or two equal rows exactly singular: det = 0.
inline constexpr float kSingularCalibrationDet = 1e-12f;

// C's LU with partial pivoting: its determinant decides invertibility, and the tare solves with
// it (one 6×6 factorisation routine in the board image, not two).
inline bool calibration_invertible(const Eigen::PartialPivLU<Mat6f>& lu) {
  return std::fabs(lu.determinant()) >= kSingularCalibrationDet;
}
inline bool calibration_invertible(const Mat6f& calibration) {
  return calibration_invertible(Eigen::PartialPivLU<Mat6f>(calibration));
}

struct TareResult {
  Vec6f bias_V;
  bool ok;  // false: calibration matrix singular or the result is not finite
};

// mean_volts: the gauge volts averaged over the tare window, no contact, arm still at R_sensor.
inline TareResult tare_bias(const FtSensorConfig& c, const Vec6f& mean_volts,
                            const Mat3f& R_sensor, const Vec3f& gravity_r) {
  const Eigen::PartialPivLU<Mat6f> lu(c.calibration);
  if (!calibration_invertible(lu)) return {c.bias_V, false};
  const Vec6f bias = mean_volts - lu.solve(carried_weight_wrench(c, R_sensor, gravity_r));
  if (!bias.allFinite()) return {c.bias_V, false};
  return {bias, true};
}

}  // namespace comanip::sensing
