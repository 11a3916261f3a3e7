#pragma once
// Telemetry frames → whole samples, with every lost sample counted (docs/can-protocol.md,
// "Telemetry"): a sample is the burst of 1 + 2n frames sharing one sequence number; between two
// samples (mod 256) seq − previous − 1 were lost, unless more than 128/rate seconds passed, when
// the counter cannot tell and the loss is round(Δt · rate) − 1; a sample with a frame missing is
// incomplete and counted as lost. "No silent loss": record and monitor report these counts.
#include <array>
#include <cstdint>
#include <functional>

#include "firmware/can/can_messages.hpp"
#include "host_tools/can/tool/param_names.hpp"

namespace comanip::can_tool {

struct TelemetrySample {
  double time_s = 0.0;       // receive time of the sample's first frame
  std::uint8_t seq = 0;
  std::uint32_t lost_before = 0;  // samples lost between the previous complete sample and this one
  can::TelemetryStatus status{};
  std::array<can::TelemetryTorques, kJoints> torques{};
  std::array<can::TelemetryMotion, kJoints> motion{};
};

class TelemetryAssembler {
 public:
  using Sink = std::function<void(const TelemetrySample&)>;
  // rate_Hz: the board's telemetry_rate (0 if unknown: the time rule is then off).
  TelemetryAssembler(float rate_Hz, Sink sink) : rate_Hz_(rate_Hz), sink_(std::move(sink)) {}

  // A telemetry frame of the node (types 0x20 + ...); other frames are ignored.
  void on_frame(const can::CanFrame& f, double time_s);
  // End of the recording: a sample still incomplete is counted lost.
  void finish();
  // At the end of a recording's duration: let the sample in progress complete, start no new one
  // (a burst cut by the end of the recording is not a loss on the bus).
  void stop_new_samples() { closing_ = true; }
  bool pending() const { return pending_; }

  std::uint64_t complete() const { return complete_; }
  std::uint64_t lost() const { return gap_lost_ + incomplete_; }
  std::uint64_t gap_lost() const { return gap_lost_; }      // never seen at all
  std::uint64_t incomplete() const { return incomplete_; }  // seen with a frame missing
  std::uint64_t malformed() const { return malformed_; }    // wrong length: counted in its sample's loss

 private:
  static constexpr std::uint32_t kAllFrames = (1u << (1 + 2 * kJoints)) - 1u;
  void start(std::uint8_t seq, double time_s);
  void close_pending();

  float rate_Hz_;
  Sink sink_;
  bool have_previous_ = false;  // a sample (complete or not) was seen
  std::uint8_t previous_seq_ = 0;
  double previous_time_s_ = 0.0;
  bool pending_ = false;
  bool closing_ = false;
  TelemetrySample sample_{};
  std::uint32_t have_ = 0;  // bit 0 status, 1 + 2j torques j, 2 + 2j motion j
  std::uint32_t lost_since_emit_ = 0;
  std::uint64_t complete_ = 0, gap_lost_ = 0, incomplete_ = 0, malformed_ = 0;
};

}  // namespace comanip::can_tool
