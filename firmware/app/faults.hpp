#pragma once
// The supervisor's faults (docs/board-firmware.md has the table with causes and clear rules,
// docs/safety.md the catalogue: detection, threshold, reaction, clearing, test). Each fault is one
// bit of a 32-bit word: the latched word is what the board keeps across a watchdog reset
// (persistent_faults.hpp) and what telemetry reports. The CAN heartbeat carries the word in 16
// bits (can::Heartbeat::faults), so there are at most 16 faults: encoder_jump took bit 10 when the
// tick check was folded into `overrun` (both say "the control step did not run on time"), and
// tare_under_load took bit 14 when a tare the board's own solve or parameter check refuses (an
// internal failure no valid input provokes) was folded into `board_fault` with the code
// kBoardCodeTareRefused. The
// names are the ones the CAN protocol and the logs use; the table below is the one place that
// lists them. sensor_residual (the sensors against the arm's dynamics) is bit 16 of the board's
// word, beyond what the heartbeat carries: can_fault_word() folds it onto tare_under_load's bit 14,
// the other fault that says "the sensors read a wrench the model does not explain" (the one at rest
// in the tare's window, this one while armed), with the same reaction; the telemetry, the
// simulator's logs and first_fault() keep it apart.
#include <array>
#include <cstdint>

namespace comanip::app {

enum FaultBit : std::uint32_t {
  kFaultEstop = 1u << 0,              // e-stop input active
  kFaultDriver = 1u << 1,             // a gate driver reports a fault
  kFaultSensor1Saturated = 1u << 2,   // a gauge of sensor 1 at a rail: overload or cable off
  kFaultSensor2Saturated = 1u << 3,
  kFaultSensor1Frozen = 1u << 4,      // a gauge (or all six) of sensor 1 unchanged for frozen_time_s
  kFaultSensor2Frozen = 1u << 5,
  kFaultNonFinite = 1u << 6,          // the law met a NaN/Inf
  kFaultBusUndervoltage = 1u << 7,    // bus below its minimum while armed
  kFaultOverCurrent = 1u << 8,        // a measured motor current above its limit
  kFaultI2t = 1u << 9,                // a motor's I²t thermal model over its limit
  kFaultEncoderJump = 1u << 10,       // a referenced joint's counter moved faster than any motor can
  kFaultOverrun = 1u << 11,           // the board saw the step overrun, or the tick did not advance
                                      // by exactly one control period (a missed or late interrupt)
  kFaultJointLimit = 1u << 12,        // a joint beyond its soft limit by more than the margin
  kFaultHostSilent = 1u << 13,        // no host_alive() within host_timeout_s while armed
  kFaultTareUnderLoad = 1u << 14,     // the tare's window reads a wrench the known bias and the
                                      // payload model do not explain: something touches
                                      // (sensing/tare.hpp tare_load_check, docs/calibration.md)
  kFaultBoard = 1u << 15,             // the board latched a CPU fault or a bring-up failure
  kFaultSensorResidual = 1u << 16,    // armed: the arm's momentum observer sees a joint torque the
                                      // motors, the sensors and the model do not explain, beyond its
                                      // threshold for its persistence (sensor_residual_detector.hpp)
};
inline constexpr int kFaultCount = 17;
inline constexpr std::uint32_t kAllFaults = (1u << kFaultCount) - 1u;
// The heartbeat's 16 bits (can::Heartbeat::faults): bits 0..15 as they are, sensor_residual folded
// onto bit 14 (above).
inline constexpr int kCanFaultCount = 16;
constexpr std::uint16_t can_fault_word(std::uint32_t word) {
  const std::uint32_t folded = (word & kFaultSensorResidual) != 0u ? std::uint32_t{kFaultTareUnderLoad} : 0u;
  return static_cast<std::uint16_t>((word | folded) & 0xFFFFu);
}

struct FaultInfo {
  std::uint32_t bit;
  const char* name;
};

inline constexpr std::array<FaultInfo, kFaultCount> kFaultTable{{
    {kFaultEstop, "estop"},
    {kFaultDriver, "driver_fault"},
    {kFaultSensor1Saturated, "sensor1_saturated"},
    {kFaultSensor2Saturated, "sensor2_saturated"},
    {kFaultSensor1Frozen, "sensor1_frozen"},
    {kFaultSensor2Frozen, "sensor2_frozen"},
    {kFaultNonFinite, "non_finite"},
    {kFaultBusUndervoltage, "bus_undervoltage"},
    {kFaultOverCurrent, "over_current"},
    {kFaultI2t, "i2t"},
    {kFaultEncoderJump, "encoder_jump"},
    {kFaultOverrun, "overrun"},
    {kFaultJointLimit, "joint_limit"},
    {kFaultHostSilent, "host_silent"},
    {kFaultTareUnderLoad, "tare_under_load"},
    {kFaultBoard, "board_fault"},
    {kFaultSensorResidual, "sensor_residual"},
}};

// kFaultBoard's code when the tare's own solve or its parameter set was refused (the board's CPU
// and bring-up codes, board/stm32f405/fault_latch.hpp, are below 0x100).
inline constexpr std::uint32_t kBoardCodeTareRefused = 0x100u;

// The name of one fault bit ("" for a word that is not exactly one known bit).
constexpr const char* fault_name(std::uint32_t bit) {
  for (const FaultInfo& f : kFaultTable) {
    if (f.bit == bit) return f.name;
  }
  return "";
}

// The lowest set bit of a fault word (0 if none): which fault a word "starts with".
constexpr std::uint32_t lowest_fault(std::uint32_t word) { return word & (~word + 1u); }

}  // namespace comanip::app
