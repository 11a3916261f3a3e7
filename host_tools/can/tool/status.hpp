#pragma once
// The outcome of one operation of the board client: an exit code with the message for the user,
// and the board's reason when it refused.
#include <cstdint>
#include <string>

#include "firmware/can/can_messages.hpp"
#include "host_tools/can/tool/exit_codes.hpp"

namespace comanip::can_tool {

struct Status {
  ExitCode code = ExitCode::kOk;
  std::string message;                    // empty when ok
  can::Reason reason = can::Reason::kOk;  // set when the board refused
  std::uint8_t index = can::kNoIndex;     // the parameter a refusal names, if any

  bool ok() const { return code == ExitCode::kOk; }
  static Status success() { return {}; }
  static Status fail(ExitCode c, std::string m) { return {c, std::move(m), can::Reason::kOk, can::kNoIndex}; }
};

}  // namespace comanip::can_tool
