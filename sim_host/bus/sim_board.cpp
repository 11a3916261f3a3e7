#include "sim_host/bus/sim_board.hpp"

#include "comanip_build_id.h"  // generated in the build tree by cmake/build_id.cmake
#include "firmware/app/passivity_gate.hpp"

namespace comanip::sim {

const app::FirmwareInfo& sim_firmware_info() {
  static const app::FirmwareInfo info = {app::kFirmwareInfoMagic, app::kFirmwareInfoLayout, COMANIP_VERSION,
                                         COMANIP_GIT_DESCRIBE, COMANIP_BUILD_TIME, "sim_host"};
  return info;
}

namespace {
app::CanNodeConfig node_config(std::uint8_t node, void* self, can::Reason (*save)(void*, const app::CanParamSet&)) {
  app::CanNodeConfig c;
  c.node = node;
  c.firmware = &sim_firmware_info();
  c.gate = app::rcm_passivity_gate<double>();
  c.store = {save, self};
  return c;
}
}  // namespace

RcmPlant SimBoard::make_plant(const Scenario& s, const PlantSetup& setup, double start_lead_s) {
  RcmPlantParams p = setup.params;
  p.start_time_s = -start_lead_s;
  return RcmPlant(p, s.initial_q);
}

SimBoard::SimBoard(const Scenario& scenario, std::uint8_t node, double start_lead_s)
    : scenario_(scenario),
      setup_(resolve_plant(scenario)),
      rig_(scenario.law, make_plant(scenario, setup_, start_lead_s)),
      node_(rig_.app(), node_config(node, this, &SimBoard::save)) {
  const auto rate = static_cast<std::uint64_t>(scenario.law.config.control_rate_Hz + 0.5f);
  steps_per_ms_ = rate >= 1000u ? rate / 1000u : 1u;
}

void SimBoard::step() {
  apply_organ_motion(scenario_, setup_, rig_.plant().time_s(), rig_.plant());
  const app::BoardOutputs& out = rig_.step();  // the interrupt, then the application's service()
  node_.on_step(out, 0.0f, false);
  ++steps_;
  node_.service(uptime_ms());
}

can::Reason SimBoard::save(void* self, const app::CanParamSet& set) {
  static_cast<SimBoard*>(self)->saved_.push_back(set);
  return can::Reason::kOk;
}

}  // namespace comanip::sim
