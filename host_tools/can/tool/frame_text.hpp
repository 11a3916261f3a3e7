#pragma once
// One CAN frame as readable text, decoded with the protocol: "node 1 Command arm token 7",
// "node 1 Heartbeat idle flags telemetry_on faults host_silent uptime 5.00 s". A frame the
// protocol does not know (type, length or field) is shown raw with why.
#include <cstdint>
#include <string>

#include "firmware/can/can_frame.hpp"

namespace comanip::can_tool {

std::string frame_text(const can::CanFrame& f);
// "041 [2] 01 07": the frame as candump shows it.
std::string frame_raw(const can::CanFrame& f);
// "estop, host_silent" or "none".
std::string fault_names(std::uint32_t faults);
// "host_present, telemetry_on" or "none".
std::string flag_names(std::uint8_t flags);
// law::StatusBit names: "torque_limited, force_ceiling" or "none".
std::string law_status_names(std::uint32_t status);

}  // namespace comanip::can_tool
