#pragma once
// The time the board client measures its deadlines with (reply timeouts, the 350 ms presence
// rule, the 100 ms host heartbeat). An interface so that tests run the protocol's timing on a
// simulated clock, advanced by a fake transport, instead of sleeping.
#include <chrono>

namespace comanip::can_tool {

class Clock {
 public:
  virtual ~Clock() = default;
  virtual double now_s() = 0;  // monotonic, seconds from an arbitrary origin
};

class SteadyClock final : public Clock {
 public:
  double now_s() override {
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
  }
};

}  // namespace comanip::can_tool
