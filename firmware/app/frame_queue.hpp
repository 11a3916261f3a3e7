#pragma once
// A fixed-capacity queue of CAN frames between one producer and one consumer: the CAN node (main
// loop) queues its replies, heartbeats and telemetry bursts; the board's transmit path (bxCAN's
// three mailboxes, refilled from the main loop or the TX-empty interrupt) or the simulated bus
// drains it. A 9-frame telemetry burst does not fit three mailboxes, hence the queue.
//
// Lock-free for exactly one producer and one consumer (head written only by push, tail only by
// pop); no heap; a full queue refuses the frame and the caller counts the loss.
#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>

#include "firmware/can/can_frame.hpp"

namespace comanip::app {

template <std::size_t N>
class FrameQueue {
  static_assert(N >= 2 && (N & (N - 1)) == 0, "a power of two: indices wrap with a mask");

 public:
  static constexpr std::size_t kCapacity = N;

  bool push(const can::CanFrame& f) noexcept {
    const std::uint32_t head = head_.load(std::memory_order_relaxed);
    if (head - tail_.load(std::memory_order_acquire) >= N) return false;
    slots_[head & (N - 1)] = f;
    head_.store(head + 1u, std::memory_order_release);
    return true;
  }
  bool pop(can::CanFrame& out) noexcept {
    const std::uint32_t tail = tail_.load(std::memory_order_relaxed);
    if (head_.load(std::memory_order_acquire) == tail) return false;
    out = slots_[tail & (N - 1)];
    tail_.store(tail + 1u, std::memory_order_release);
    return true;
  }
  std::size_t size() const noexcept {
    return head_.load(std::memory_order_acquire) - tail_.load(std::memory_order_acquire);
  }
  std::size_t free_slots() const noexcept { return N - size(); }

 private:
  std::array<can::CanFrame, N> slots_{};
  std::atomic<std::uint32_t> head_{0};
  std::atomic<std::uint32_t> tail_{0};
};

}  // namespace comanip::app
