#pragma once
// The minimal plant matched to a law parameter set, and the lockstep rig on it.
#include <array>
#include <cstdint>

#include "firmware/law/rcm_law.hpp"
#include "sim_host/lockstep/lockstep_rig.hpp"
#include "sim_host/minimal_plant/minimal_plant.hpp"

namespace comanip::sim {

// The plant matching a law parameter set: same geometry, motors, encoders and sensors (the
// sensors' true calibration is the one the firmware holds; no gauge noise).
MinimalPlantParams plant_for(const law::RcmParams& p);

// The lockstep rig on the minimal plant.
template <class Law>
class LoopRig : public LockstepRig<Law, MinimalPlant> {
 public:
  LoopRig(const law::RcmParams& params, const MinimalPlantParams& plant_params, const Vec4d& q0)
      : LockstepRig<Law, MinimalPlant>(params, MinimalPlant(plant_params, q0), q0) {}
};

}  // namespace comanip::sim
