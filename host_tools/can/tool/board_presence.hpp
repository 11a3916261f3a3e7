#pragma once
// What the host knows of one board from its heartbeats (docs/can-protocol.md, "Heartbeats and
// timeouts"): present from the first heartbeat, lost when 350 ms pass without one, rebooted when
// the uptime goes back by more than its 24-bit wrap explains (46.6 h of 10 ms counts: a wrap
// advances the uptime, modulo 2^24, by about the host's time since the previous heartbeat; a reboot
// by nearly the whole period). Fed by the board client in the background of every wait.
#include <cstdint>
#include <optional>

#include "firmware/can/can_messages.hpp"

namespace comanip::can_tool {

inline constexpr double kLostAfter_s = 0.35;  // three 100 ms periods missed, plus jitter
// An uptime that goes back by a wrap may advance this much more than the host's clock (frames
// delivered late in a batch, the two clocks' drift) and still be a wrap, not a reboot.
inline constexpr double kWrapSlack_s = 1.0;

class BoardPresence {
 public:
  void on_heartbeat(const can::Heartbeat& hb, double now_s) {
    if (last_ && hb.uptime_10ms < last_->uptime_10ms) {
      // Modular advance in seconds: a wrap advances about now_s − last_heard_s_.
      const double advance_s =
          static_cast<double>((hb.uptime_10ms + can::kUptimeWrap - last_->uptime_10ms) % can::kUptimeWrap) /
          can::kUptimeCountsPerSecond;
      if (advance_s > now_s - last_heard_s_ + kWrapSlack_s) ++reboots_;
    }
    last_ = hb;
    last_heard_s_ = now_s;
    ++count_;
  }
  bool ever_heard() const { return last_.has_value(); }
  // Present now: heard within the last 350 ms.
  bool present(double now_s) const { return last_ && now_s - last_heard_s_ <= kLostAfter_s; }
  bool lost(double now_s) const { return last_ && now_s - last_heard_s_ > kLostAfter_s; }
  const std::optional<can::Heartbeat>& last() const { return last_; }
  double last_heard_s() const { return last_heard_s_; }
  // Times the uptime went back (not by its wrap) since this host started listening.
  unsigned reboots() const { return reboots_; }
  std::uint64_t count() const { return count_; }

 private:
  std::optional<can::Heartbeat> last_;
  double last_heard_s_ = 0.0;
  unsigned reboots_ = 0;
  std::uint64_t count_ = 0;
};

}  // namespace comanip::can_tool
