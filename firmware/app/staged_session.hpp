#pragma once
// The staged session (docs/can-protocol.md, "Parameters", the staged set): a copy of the law's gains that
// staged ParamWrites change one value at a time, each checked alone and counted, and that a
// commit applies whole (through CanNode's validation and passivity gate) or not at all. This
// holds the copy, the count and the session's clock; beginning and committing need the
// application and the gate, and are the node's.
#include <cstdint>

#include "firmware/app/joint_controller.hpp"
#include "firmware/can/can_params.hpp"

namespace comanip::app {

class StagedSession {
 public:
  bool open() const noexcept { return open_; }
  const law::Gains<kJoints>& gains() const noexcept { return gains_; }
  std::uint8_t writes() const noexcept { return writes_; }  // staged writes accepted (saturates at 255)

  // Opens (or reopens) a session on the gains in force.
  void begin(const law::Gains<kJoints>& in_force, std::uint32_t now_ms) noexcept {
    open_ = true;
    gains_ = in_force;
    writes_ = 0;
    last_ms_ = now_ms;
  }
  void touch(std::uint32_t now_ms) noexcept { last_ms_ = now_ms; }
  void close() noexcept { open_ = false; }
  // A session left open `timeout_ms` is aborted.
  void expire(std::uint32_t now_ms, std::uint32_t timeout_ms) noexcept {
    if (open_ && now_ms - last_ms_ >= timeout_ms) open_ = false;
  }

  // A staged write of the law's gain at `index` (an open session; spec: its table entry): the
  // value alone (finite, in range), then into the staged copy and counted; refused, nothing changes.
  can::Reason write(std::uint8_t index, const law::GainSpec& spec, float value, std::uint32_t now_ms) noexcept {
    last_ms_ = now_ms;
    const can::Reason r = can::value_error(spec, value);
    if (r != can::Reason::kOk) return r;
    can::ParamSet<kJoints> set{};
    set.gains = gains_;
    *can::param_value<kJoints>(set, index) = value;
    gains_ = set.gains;
    if (writes_ < 255u) ++writes_;
    return r;
  }

 private:
  bool open_ = false;
  law::Gains<kJoints> gains_{};
  std::uint8_t writes_ = 0;
  std::uint32_t last_ms_ = 0;
};

}  // namespace comanip::app
