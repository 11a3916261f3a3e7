#pragma once
// What the law takes and gives each control period (docs/control-law.md): raw samples in, PWM duties and a
// telemetry record out. The raw sample is what the board's drivers (ADC1/2 DMA, TIM2–5, ADC3) and
// the simulator's devices deliver; nothing in it is converted yet.
#include <array>
#include <cstdint>

#include "firmware/sensing/ft_sensor.hpp"

namespace comanip::law {

template <int n>
struct RawSample {
  sensing::GaugeCounts sensor1_counts{};  // F/T sensor 1 (organ side), six gauges, same instant as 2
  sensing::GaugeCounts sensor2_counts{};  // F/T sensor 2 (handle)
  std::array<std::uint32_t, static_cast<std::size_t>(n)> encoder_counts{};  // raw counter values (wrapping)
  std::array<std::uint16_t, static_cast<std::size_t>(n)> motor_current_counts{};
  std::uint16_t bus_voltage_counts = 0;
  std::uint32_t tick = 0;  // free-running, at LawConfig::tick_rate_Hz; integer, never seconds
};

// Status bits of one step. The law reports; the application's supervisor decides which latch.
enum StatusBit : std::uint32_t {
  kNotConfigured = 1u << 0,     // no parameter set committed: duties are zero
  kNotReset = 1u << 1,          // encoders not referenced (reset() not called): duties are zero
  kSensor1Saturated = 1u << 2,  // a gauge of sensor 1 at a rail (overload or cable off)
  kSensor2Saturated = 1u << 3,
  kTorqueLimited = 1u << 4,     // some joint command at its limit
  kForceCeiling = 1u << 5,      // τ_d scaled down by the organ-force ceiling
  kKinematicSingular = 1u << 6, // commanded tip force undefined: τ_d set to zero
  kBusUndervoltage = 1u << 7,   // bus below its minimum: duties are zero
  kTickIrregular = 1u << 8,     // the tick did not advance by one control period
  kOverCurrent = 1u << 9,       // a measured motor current above its limit
  kNonFinite = 1u << 10,        // a NaN/Inf reached the command: duties are zero
};
// Their names, bit 0 first (the tool's `status`, the DBC's one-bit signals law_status_<name>).
inline constexpr std::array<const char*, 11> kStatusBitNames{
    "not_configured", "not_reset",        "sensor1_saturated", "sensor2_saturated", "torque_limited", "force_ceiling",
    "kinematic_singular", "bus_undervoltage", "tick_irregular", "over_current",      "non_finite"};
static_assert(kNonFinite == 1u << (kStatusBitNames.size() - 1));

template <int n>
struct Telemetry {
  using Joint = std::array<float, static_cast<std::size_t>(n)>;
  std::uint32_t tick = 0;
  std::uint32_t status = 0;
  float beta = 0.0f;
  float bus_V = 0.0f;
  float tip_force_command_N = 0.0f;  // |f_d| of the organ-force ceiling
  // Joint space; generalised forces in N·m (revolute joints) or N (the insertion).
  Joint q{};      // rad or m
  Joint qd{};     // rad/s or m/s (estimated)
  Joint tau_s{};  // surgeon's torque Jᵀ(−w_u)
  Joint tau_e{};  // instrument on organ Jᵀ w_e
  Joint tau_d{};  // β G τ_s after the organ-force ceiling
  Joint eps{};    // ε_τ = τ_d − τ_e
  Joint tau{};    // command after the limits
  Joint current_A{};
  Joint duty{};
  // Wrenches in the instrument frame F_ins (x, y across the instrument, z along its axis from the
  // fulcrum to the tip; R_ins of the pose at q takes them to F_r), [f; m] (N, N·m), both at O1.
  std::array<float, 6> organ_on_instrument{};    // −w_e
  std::array<float, 6> surgeon_on_instrument{};  // −w_u (after T12)
};

template <int n>
struct Outputs {
  std::array<float, static_cast<std::size_t>(n)> duty{};  // signed PWM duty per motor, |duty| ≤ duty limit (0: zero mean voltage)
  Telemetry<n> telemetry{};
};

}  // namespace comanip::law
