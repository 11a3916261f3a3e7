#pragma once
// The telemetry tap (docs/can-protocol.md, "Telemetry"): the control interrupt keeps one sample in
// every N steps, with the longest step and the overruns since the previous one, and hands it to
// the main loop through a one-slot hand-off; the main loop turns it into the sample's burst of
// frames (firmware/can/can_telemetry.hpp) when the transmit queue has room for it.
//
// The slot: the interrupt writes it while `full_` is false, the main loop reads it while true
// (release/acquire on `full_`). A sample the interrupt takes while the slot is still full is
// counted, not queued; its sequence number is spent, so the receiver sees the gap. Constant time
// in the interrupt, no heap, no lock.
#include <atomic>
#include <cstddef>
#include <cstdint>

#include "firmware/app/frame_queue.hpp"
#include "firmware/app/joint_controller.hpp"
#include "firmware/can/can_telemetry.hpp"

namespace comanip::app {

// The node's transmit queue (replies, heartbeats, telemetry bursts).
using CanTxQueue = FrameQueue<64>;

class TelemetryTap {
 public:
  // ---- main loop -----------------------------------------------------------------------------
  // One sample every `steps` control steps; 0: telemetry off.
  void set_steps_per_sample(std::uint32_t steps) noexcept { steps_per_sample_.store(steps, std::memory_order_relaxed); }

  // The waiting sample, if any, as its burst into `tx` if the queue keeps `reserve` frames free
  // after it (for replies), else dropped; the slot is free again either way. Returns the frames
  // the queue refused (none: its room was checked).
  std::uint32_t send(std::uint8_t node, CanTxQueue& tx, std::size_t reserve) noexcept {
    if (!full_.load(std::memory_order_acquire)) return 0u;
    std::uint32_t refused = 0;
    const std::uint32_t frames = can::telemetry_frames_per_sample(kJoints);
    if (tx.free_slots() >= frames + reserve) {
      const auto burst = can::telemetry_burst<kJoints>(record_, record_seq_, record_step_time_us_, record_overruns_);
      for (const can::CanFrame& f : can::encode(node, burst))
        if (!tx.push(f)) ++refused;
    } else {
      ++dropped_;  // the sequence counter shows the gap to the receiver
    }
    full_.store(false, std::memory_order_release);
    samples_ = samples_taken_.load(std::memory_order_relaxed);
    dropped_ += busy_.exchange(0u, std::memory_order_relaxed);
    return refused;
  }
  // Samples the interrupt has taken, as of the last sample sent or dropped.
  std::uint32_t samples() const noexcept { return samples_; }
  // Samples not sent: the slot was still full, or the queue had no room.
  std::uint32_t dropped() const noexcept { return dropped_; }

  // ---- interrupt -------------------------------------------------------------------------------
  // `applied_duty`: the duties the bridges were given this step (BoardOutputs::duty: zero unless
  // armed), which the sample sends in place of the law's computed ones: what a bench sees is what
  // the motors got, not what the law asked while the board held them safe.
  void on_step(const law::Telemetry<kJoints>& telemetry, const JointArray& applied_duty, float step_time_us,
               bool overrun) noexcept {
    const std::uint32_t every = steps_per_sample_.load(std::memory_order_relaxed);
    if (every == 0u) {
      count_ = 0;
      return;
    }
    if (step_time_us > step_time_us_) step_time_us_ = step_time_us;
    if (overrun) ++overruns_;
    if (++count_ < every) return;
    count_ = 0;
    const std::uint8_t seq = seq_++;  // every sample taken has its number, sent or not
    samples_taken_.store(samples_taken_.load(std::memory_order_relaxed) + 1u, std::memory_order_relaxed);
    if (full_.load(std::memory_order_acquire)) {
      busy_.store(busy_.load(std::memory_order_relaxed) + 1u, std::memory_order_relaxed);
    } else {
      record_ = telemetry;
      record_.duty = applied_duty;
      record_seq_ = seq;
      record_step_time_us_ = step_time_us_;
      record_overruns_ = static_cast<std::uint8_t>(overruns_ > 255u ? 255u : overruns_);
      full_.store(true, std::memory_order_release);
    }
    step_time_us_ = 0.0f;
    overruns_ = 0;
  }

 private:
  // Interrupt side: the decimation and what it accumulates between samples.
  std::atomic<std::uint32_t> steps_per_sample_{0};  // 0: telemetry off
  std::uint32_t count_ = 0;
  std::uint8_t seq_ = 0;
  float step_time_us_ = 0.0f;
  std::uint32_t overruns_ = 0;
  // The slot.
  law::Telemetry<kJoints> record_{};
  std::uint8_t record_seq_ = 0;
  float record_step_time_us_ = 0.0f;
  std::uint8_t record_overruns_ = 0;
  std::atomic<bool> full_{false};
  // Counts the interrupt keeps for the main loop.
  std::atomic<std::uint32_t> samples_taken_{0};
  std::atomic<std::uint32_t> busy_{0};
  // Main-loop side.
  std::uint32_t samples_ = 0;
  std::uint32_t dropped_ = 0;
};

}  // namespace comanip::app
