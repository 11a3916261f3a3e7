#include "sim_host/plant/reference_plant.hpp"

#include <cmath>

namespace comanip::sim {

FtSensorDeviceParams sensor_device_for(const sensing::FtSensorConfig& c) {
  FtSensorDeviceParams d;
  d.calibration = c.calibration.cast<double>();
  d.offset_V = c.bias_V.cast<double>();
  d.volts_per_count = static_cast<double>(c.volts_per_count);
  d.carried_mass_kg = static_cast<double>(c.carried_mass_kg);
  d.carried_com_m = c.carried_com_m.cast<double>();
  d.full_scale_counts = c.adc_full_scale_counts;
  return d;
}

RcmPlantParams reference_plant(const law::RcmParams& controller) {
  const auto& c = controller.config;
  RcmPlantParams p;
  p.arm = arm::cast_params<double>(c.arm);
  // The real arm is not its model: +8 % on the cradle, −6 % on the instrument, COMs moved.
  p.arm.pitch_mass_kg *= 1.08;
  p.arm.pitch_com_m += Eigen::Vector3d(0.004, -0.003, 0.005);
  p.arm.roll_mass_kg *= 0.95;
  p.arm.insertion_mass_kg *= 0.94;
  p.arm.insertion_com_from_tip_m += 0.01;
  p.arm.yaw_inertia_kgm2 *= 1.1;
  constexpr double kTwoPi = 6.28318530717958647692;
  for (std::size_t j = 0; j < 4; ++j) {
    const auto& m = c.motors[j];
    auto& d = p.drives[j];
    d.resistance_ohm = static_cast<double>(m.resistance_ohm);
    d.inductance_H = 0.5e-3;
    d.torque_constant_NmA = static_cast<double>(m.torque_constant_NmA);
    d.gear_ratio = static_cast<double>(m.gear_ratio);
    d.gear_efficiency = 1.0;
    d.rotor_inertia_kgm2 = static_cast<double>(m.rotor_inertia_kgm2);
    d.amps_per_count = static_cast<double>(m.amps_per_count);
    d.current_zero_counts = static_cast<double>(m.current_zero_counts);
    d.counter_bits = c.encoders[j].counter_bits;
    // The encoder the firmware's scale describes: counts per motor revolution.
    d.counts_per_motor_rev =
        kTwoPi / (static_cast<double>(c.encoders[j].position_per_count) * static_cast<double>(m.gear_ratio));
  }
  // Friction the law does not compensate (joint side): viscous and Coulomb.
  p.drives[0].viscous_friction = p.drives[1].viscous_friction = 0.03;
  p.drives[0].coulomb_friction = p.drives[1].coulomb_friction = 0.01;
  p.drives[2].viscous_friction = 0.003;
  p.drives[2].coulomb_friction = 0.002;
  p.drives[3].viscous_friction = 0.5;
  p.drives[3].coulomb_friction = 0.1;
  p.bus_V = 24.0;
  p.bus_volts_per_count = static_cast<double>(c.bus_volts_per_count);
  p.sensor1 = sensor_device_for(c.sensor1);
  p.sensor2 = sensor_device_for(c.sensor2);
  return p;
}

}  // namespace comanip::sim
