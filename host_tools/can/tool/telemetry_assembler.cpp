#include "host_tools/can/tool/telemetry_assembler.hpp"

#include <cmath>

#include "firmware/can/can_transfer.hpp"

namespace comanip::can_tool {

void TelemetryAssembler::close_pending() {
  if (!pending_) return;
  pending_ = false;
  if (have_ == kAllFrames) {
    sample_.lost_before = lost_since_emit_;
    lost_since_emit_ = 0;
    ++complete_;
    if (sink_) sink_(sample_);
  } else {
    ++incomplete_;
    if (lost_since_emit_ < 0xFFFFFFFFu) ++lost_since_emit_;
  }
}

void TelemetryAssembler::start(std::uint8_t seq, double time_s) {
  if (have_previous_) {
    std::uint64_t gap = can::samples_lost(previous_seq_, seq);
    const double dt = time_s - previous_time_s_;
    // From 128 lost on the counter wraps into ambiguity: the receive times decide.
    if (rate_Hz_ > 0.0f && dt > 128.0 / static_cast<double>(rate_Hz_)) {
      // Receive times are input: two frames 1.7e9 s apart (an epoch clock against one from 0) make
      // 8.5e10 at 50 Hz, past uint32. Range-checked before the conversion (a double beyond the
      // integer type is undefined); beyond 2^63 the count saturates.
      const double n = std::round(dt * static_cast<double>(rate_Hz_)) - 1.0;
      constexpr double kMax = 9.2e18;  // < 2^63: exact-enough and convertible
      gap = !(n > 0.0) ? 0u : n < kMax ? static_cast<std::uint64_t>(n) : static_cast<std::uint64_t>(kMax);
    }
    gap_lost_ += gap;
    // lost_before is 32 bits: it saturates (the 64-bit gap_lost() keeps the count).
    const std::uint64_t since = static_cast<std::uint64_t>(lost_since_emit_) + gap;
    lost_since_emit_ = since > 0xFFFFFFFFu ? 0xFFFFFFFFu : static_cast<std::uint32_t>(since);
  }
  have_previous_ = true;
  previous_seq_ = seq;
  previous_time_s_ = time_s;
  pending_ = true;
  have_ = 0;
  sample_ = TelemetrySample{};
  sample_.time_s = time_s;
  sample_.seq = seq;
}

void TelemetryAssembler::on_frame(const can::CanFrame& f, double time_s) {
  const int type = can::type_of(f.id);
  const int first = static_cast<int>(can::MsgType::kTelemetryStatus);
  const int slot = type - first;  // 0 status, 1 + 2j torques, 2 + 2j motion
  if (slot < 0 || slot > 2 * kJoints) return;
  if (f.len < 1) {
    ++malformed_;
    return;
  }
  const std::uint8_t seq = f.data[0];
  if (pending_ && seq != sample_.seq) close_pending();
  if (!pending_) {
    if (closing_) return;
    // A late or repeated frame of the sample just closed is not a new sample 255 ahead.
    if (have_previous_ && seq == previous_seq_) return;
    start(seq, time_s);
  }
  bool ok = false;
  if (slot == 0) {
    ok = can::decode(f, sample_.status) == can::DecodeStatus::kOk;
  } else if (slot % 2 == 1) {
    can::TelemetryTorques t{};
    ok = can::decode(f, t) == can::DecodeStatus::kOk;
    if (ok) sample_.torques[t.joint] = t;
  } else {
    can::TelemetryMotion m{};
    ok = can::decode(f, m) == can::DecodeStatus::kOk;
    if (ok) sample_.motion[m.joint] = m;
  }
  if (!ok) {
    ++malformed_;  // the sample stays incomplete
    return;
  }
  have_ |= 1u << slot;
  if (have_ == kAllFrames) close_pending();
}

void TelemetryAssembler::finish() { close_pending(); }

}  // namespace comanip::can_tool
