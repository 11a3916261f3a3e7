#pragma once
// Telemetry on the bus: one law::Telemetry record → one burst of 1 + 2n frames sharing a sequence
// number (TelemetryStatus, then per joint TelemetryTorques and TelemetryMotion, in identifier
// order), and the bus load a telemetry rate costs, against the budget the board enforces.
#include <array>
#include <cmath>
#include <cstdint>

#include "firmware/can/can_frame.hpp"
#include "firmware/can/can_messages.hpp"
#include "firmware/law/law_io.hpp"

namespace comanip::can {

// ---- bus load ---------------------------------------------------------------------------------
// The board's own traffic must fit in half of the bus (kBusLoadBudget), counted at the worst-case
// stuffing: the other half is the host's requests, the replies, arbitration slack, error frames,
// and other boards (the sum over the boards on one bus must also stay within the budget: the tool
// checks that, the board cannot see the others).
inline constexpr float kBusLoadBudget = 0.5f;
inline constexpr float kHeartbeatPeriod_s = 0.1f;
inline constexpr std::uint32_t kHeartbeatRate_Hz = 10;

constexpr std::uint32_t telemetry_frames_per_sample(int joints) { return 1u + 2u * static_cast<std::uint32_t>(joints); }
// Every telemetry frame carries 8 bytes: 135 bits at worst.
constexpr std::uint32_t telemetry_bits_per_sample(int joints) {
  return telemetry_frames_per_sample(joints) * frame_bits_worst_case(8);
}
constexpr std::uint32_t heartbeat_bits_per_second() { return kHeartbeatRate_Hz * frame_bits_worst_case(Heartbeat::kLen); }
// Fraction of the bus one board's heartbeat and telemetry at `rate_Hz` take, at worst.
constexpr float board_bus_load(float rate_Hz, int joints) {
  return (rate_Hz * static_cast<float>(telemetry_bits_per_sample(joints)) +
          static_cast<float>(heartbeat_bits_per_second())) /
         static_cast<float>(kBitRate);
}
// The highest rate within the budget (not necessarily a divisor of the control rate).
constexpr float max_telemetry_rate_Hz(int joints) {
  return (kBusLoadBudget * static_cast<float>(kBitRate) - static_cast<float>(heartbeat_bits_per_second())) /
         static_cast<float>(telemetry_bits_per_sample(joints));
}

// The lowest rate but 0 (off). The decimation is a whole number of control steps held in 32 bits:
// without a floor, 10 kHz / 1e-9 Hz = 1e13 is a "whole" float that no uint32 holds. From 1 Hz the
// steps are at most 40 000 (the highest control rate), exact in float.
inline constexpr float kMinTelemetryRate_Hz = 1.0f;

// Why a telemetry rate is refused (kOk: it is not). 0 turns telemetry off. A rate must be at least
// kMinTelemetryRate_Hz, fit the budget and divide the control rate into a whole number of steps
// (evenly spaced samples).
inline Reason telemetry_rate_error(float rate_Hz, float control_rate_Hz, int joints) {
  if (!std::isfinite(rate_Hz)) return Reason::kNotFinite;
  if (rate_Hz == 0.0f) return Reason::kOk;
  if (rate_Hz < kMinTelemetryRate_Hz) return Reason::kOutOfRange;  // also < 0
  if (board_bus_load(rate_Hz, joints) > kBusLoadBudget) return Reason::kBusLoad;
  const float steps = control_rate_Hz / rate_Hz;
  if (!std::isfinite(steps) || steps < 1.0f || !math::near_whole(steps, 1e-3f))
    return Reason::kInconsistent;
  return Reason::kOk;
}

// ---- one record → one burst -------------------------------------------------------------------
template <int n>
struct TelemetryBurst {
  static_assert(n >= 1 && n <= kMaxTelemetryJoints, "telemetry message types exist for 6 joints");
  TelemetryStatus status{};
  std::array<TelemetryTorques, static_cast<std::size_t>(n)> torques{};
  std::array<TelemetryMotion, static_cast<std::size_t>(n)> motion{};
};

// step_time_us and overruns are the board's measures since the previous burst (the law does not
// time itself).
template <int n>
TelemetryBurst<n> telemetry_burst(const law::Telemetry<n>& t, std::uint8_t seq, float step_time_us,
                                  std::uint8_t overruns) {
  TelemetryBurst<n> b{};
  b.status.seq = seq;
  b.status.law_status = static_cast<std::uint16_t>(t.status & 0xFFFFu);
  b.status.beta = t.beta;
  b.status.step_time_us = step_time_us;
  b.status.overruns = overruns;
  for (int j = 0; j < n; ++j) {
    const auto i = static_cast<std::size_t>(j);
    b.torques[i] = {static_cast<std::uint8_t>(j), seq, t.tau_s[i], t.tau_e[i], t.tau_d[i], t.duty[i]};
    b.motion[i] = {static_cast<std::uint8_t>(j), seq, t.eps[i], t.q[i], t.qd[i]};
  }
  return b;
}

template <int n>
std::array<CanFrame, 1u + 2u * static_cast<std::size_t>(n)> encode(std::uint8_t node, const TelemetryBurst<n>& b) {
  std::array<CanFrame, 1u + 2u * static_cast<std::size_t>(n)> frames{};
  frames[0] = encode(node, b.status);
  for (std::size_t i = 0; i < static_cast<std::size_t>(n); ++i) {
    frames[1 + 2 * i] = encode(node, b.torques[i]);
    frames[2 + 2 * i] = encode(node, b.motion[i]);
  }
  return frames;
}

}  // namespace comanip::can
