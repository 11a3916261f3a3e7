#pragma once
// A 6-axis F/T sensor as hardware: the wrench on its tool side plus the weight of what it carries
// gives gauge voltages through the inverse of its (true) calibration matrix; the ADC adds the
// gauge offsets and noise, quantises to 12 bits and clips at the rails. The firmware holds its own
// copy of the calibration and the offsets (from its tare), which may differ from these.
#include <Eigen/LU>

#include "firmware/sensing/ft_sensor.hpp"
#include "sim_host/plant/adc.hpp"
#include "sim_host/plant/gaussian_noise.hpp"

namespace comanip::sim {

struct FtSensorDeviceParams {
  Eigen::Matrix<double, 6, 6> calibration = Eigen::Matrix<double, 6, 6>::Identity();  // V → [f; m]
  Eigen::Matrix<double, 6, 1> offset_V = Eigen::Matrix<double, 6, 1>::Constant(1.65);
  double volts_per_count = 3.3 / 4096.0;
  double noise_V_rms = 0.0;  // per gauge, white, at the ADC input
  double carried_mass_kg = 0.0;
  Eigen::Vector3d carried_com_m = Eigen::Vector3d::Zero();  // in the sensor frame, from O_i
  int full_scale_counts = 4095;
};

class FtSensorDevice {
 public:
  explicit FtSensorDevice(const FtSensorDeviceParams& p)
      : p_(p), volts_of_wrench_(p.calibration.inverse()), counts_per_volt_(1.0 / p.volts_per_count) {}

  // external_r: the world's wrench on the carried body at O_i, F_r. R: the sensor frame in F_r.
  sensing::GaugeCounts counts(const Eigen::Matrix<double, 6, 1>& external_r, const Eigen::Matrix3d& R,
                              const Eigen::Vector3d& gravity_r, GaussianNoise& noise) const {
    const Eigen::Vector3d weight = p_.carried_mass_kg * (R.transpose() * gravity_r);
    Eigen::Matrix<double, 6, 1> w;
    w << R.transpose() * external_r.head<3>() + weight,
        R.transpose() * external_r.tail<3>() + p_.carried_com_m.cross(weight);
    return counts_of_wrench(w, noise);
  }
  // The same for a pure force at O_i (what the plant applies: the organ's and the hand's forces
  // act at O1 and O2, without moments). The moment's rotation, Rᵀ 0, is left out: it adds exact
  // zeros, so the counts are those of counts() above bit for bit.
  sensing::GaugeCounts counts_of_force(const Eigen::Vector3d& force_r, const Eigen::Matrix3d& R,
                                       const Eigen::Vector3d& gravity_r, GaussianNoise& noise) const {
    const Eigen::Vector3d weight = p_.carried_mass_kg * (R.transpose() * gravity_r);
    Eigen::Matrix<double, 6, 1> w;
    w << R.transpose() * force_r + weight, p_.carried_com_m.cross(weight);
    return counts_of_wrench(w, noise);
  }
  const FtSensorDeviceParams& params() const { return p_; }
  // An injected reading error (sim_host/runner/fault_injection.hpp, `sensor_offset`): from now on
  // the sensor reads `gain` times the wrench on it plus `offset` (sensor frame, [f; m], N and N·m)
  // as if it were the true one: a drifted bridge offset or gain, a loosened mount. Before the
  // noise and the ADC, as a real drift would be. gain 1 and offset 0 put it back.
  void set_reading_error(double gain, const Eigen::Matrix<double, 6, 1>& offset) {
    error_gain_ = gain;
    error_offset_ = offset;
  }

 private:
  // The wrench in the sensor frame (its weight included) → gauge volts → noise → counts.
  sensing::GaugeCounts counts_of_wrench(const Eigen::Matrix<double, 6, 1>& w, GaussianNoise& noise) const {
    Eigen::Matrix<double, 6, 1> volts = volts_of_wrench_ * (error_gain_ * w + error_offset_) + p_.offset_V;
    if (p_.noise_V_rms > 0.0) {
      double n[6];
      noise.fill(n, 6, p_.noise_V_rms);
      for (int k = 0; k < 6; ++k) volts(k) += n[k];
    }
    sensing::GaugeCounts out{};
    // Times the reciprocal: a division per gauge was a tenth of the sensor's cost (its latency).
    for (int k = 0; k < 6; ++k) out[static_cast<std::size_t>(k)] = adc_counts(volts(k) * counts_per_volt_, p_.full_scale_counts);
    return out;
  }

  FtSensorDeviceParams p_;
  Eigen::Matrix<double, 6, 6> volts_of_wrench_;
  double counts_per_volt_;
  double error_gain_ = 1.0;
  Eigen::Matrix<double, 6, 1> error_offset_ = Eigen::Matrix<double, 6, 1>::Zero();
};

}  // namespace comanip::sim
