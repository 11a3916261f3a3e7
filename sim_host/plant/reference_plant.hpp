#pragma once
// The plant that stands for the reference board and arm: the hardware the controller's parameter
// set describes (same geometry, motors, encoders, sensors), with the plant's own figures where a
// real arm differs from its model — masses and centres of mass a few per cent off, friction and
// winding inductance the controller does not model.
#include "firmware/law/rcm_law.hpp"
#include "sim_host/plant/rcm_plant.hpp"

namespace comanip::sim {

RcmPlantParams reference_plant(const law::RcmParams& controller);

// The physical sensor the firmware's configuration describes (calibration, offsets, carried
// body), without noise: what the firmware would read from a perfect instance of it.
FtSensorDeviceParams sensor_device_for(const sensing::FtSensorConfig& c);

}  // namespace comanip::sim
