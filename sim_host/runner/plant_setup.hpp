#pragma once
// From a scenario's relative description to the plant's absolute one: where the organ's surface
// lies and which way it faces, the surgeon's intended handle path and push in F_r, all from the
// instrument's pose at the start (the plant's own kinematics, not the controller's).
#include <Eigen/Core>

#include "sim_host/plant/rcm_plant.hpp"
#include "sim_host/scenario/scenario.hpp"

namespace comanip::sim {

struct PlantSetup {
  RcmPlantParams params;
  Eigen::Vector3d organ_surface_m = Eigen::Vector3d::Zero();  // at motion offset 0
  Eigen::Vector3d organ_normal = Eigen::Vector3d::UnitZ();    // outward
  Eigen::Vector3d instrument_axis = Eigen::Vector3d::UnitZ(); // at the start, towards the tip
};

PlantSetup resolve_plant(const Scenario& s);

// The organ surface's offset along its normal at time t (piecewise linear, held at the ends).
double organ_offset_m(const Scenario& s, double t_s);

// Moves the plant's organ surface to where the scenario's organ motion has it at time t.
void apply_organ_motion(const Scenario& s, const PlantSetup& setup, double t_s, RcmPlant& plant);

}  // namespace comanip::sim
