#include "sim_host/minimal_plant/loop_rig.hpp"

namespace comanip::sim {

namespace {
SensorTruth truth_of(const sensing::FtSensorConfig& c) {
  SensorTruth t;
  t.calibration = c.calibration;
  t.bias_V = c.bias_V;
  t.volts_per_count = c.volts_per_count;
  t.carried_mass_kg = c.carried_mass_kg;
  t.carried_com_m = c.carried_com_m;
  t.full_scale_counts = c.adc_full_scale_counts;
  return t;
}
}  // namespace

MinimalPlantParams plant_for(const law::RcmParams& p) {
  MinimalPlantParams m;
  m.arm = arm::cast_params<double>(p.config.arm);
  m.motors = p.config.motors;
  m.encoders = p.config.encoders;
  m.bus_volts_per_count = p.config.bus_volts_per_count;
  m.sensor1 = truth_of(p.config.sensor1);
  m.sensor2 = truth_of(p.config.sensor2);
  return m;
}

}  // namespace comanip::sim
