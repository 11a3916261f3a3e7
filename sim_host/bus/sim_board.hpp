#pragma once
// One simulated board on the bus: the firmware's application (JointController, the law inside)
// and its CAN node (firmware/app/can_node.hpp), stepped against the scenario's plant in lockstep
// (BoardRig), exactly as the board's interrupt and main loop run them. What differs from the
// board is only what is around it: the passivity gate runs the host's double-precision check,
// `save` goes to memory, and the loop timing reported in telemetry is 0 (the host does not time
// the step; the board measures it with the DWT).
//
// The board comes up by itself (configured at power-on, homing on the absolute reference, tare at
// rest) and then waits in idle for the host: arming, β and the gains are the host's, over CAN.
// The scenario's β schedule is not applied.
#include <cstdint>
#include <optional>
#include <vector>

#include "firmware/app/can_node.hpp"
#include "sim_host/lockstep/board_rig.hpp"
#include "sim_host/runner/plant_setup.hpp"
#include "sim_host/scenario/scenario.hpp"

namespace comanip::sim {

class SimBoard {
 public:
  // `node` 1..31. The plant's clock starts at −start_lead_s, so that the board is idle by t = 0,
  // when the scenario's surgeon grasps the instrument.
  SimBoard(const Scenario& scenario, std::uint8_t node, double start_lead_s = 0.5);
  SimBoard(const SimBoard&) = delete;
  SimBoard& operator=(const SimBoard&) = delete;

  // One control period: the interrupt (application step, telemetry tap), then the main loop
  // (service of the application and of the node).
  void step();
  // A frame from the bus, as the board's receive FIFO hands it to the main loop.
  void receive(const can::CanFrame& frame) { node_.receive(frame, uptime_ms()); }
  bool pop_tx(can::CanFrame& out) { return node_.pop_tx(out); }

  std::uint32_t uptime_ms() const { return static_cast<std::uint32_t>(steps_ / steps_per_ms_); }
  double time_s() const { return rig_.plant().time_s(); }
  std::uint8_t node_id() const { return node_.node(); }
  BoardRig& rig() { return rig_; }
  const BoardRig& rig() const { return rig_; }
  app::CanNode& node() { return node_; }
  const std::vector<app::CanParamSet>& saved() const { return saved_; }
  const std::string& why() const { return rig_.why(); }

 private:
  static can::Reason save(void* self, const app::CanParamSet& set);
  static RcmPlant make_plant(const Scenario& s, const PlantSetup& setup, double start_lead_s);

  const Scenario& scenario_;
  PlantSetup setup_;
  BoardRig rig_;
  app::CanNode node_;
  std::uint64_t steps_ = 0;
  std::uint64_t steps_per_ms_ = 10;
  std::vector<app::CanParamSet> saved_;
};

// The simulator's firmware identity (version and git state of the build).
const app::FirmwareInfo& sim_firmware_info();

}  // namespace comanip::sim
