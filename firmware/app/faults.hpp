#pragma once
// The supervisor's faults (docs/board-firmware.md has the table with causes and clear rules,
// docs/safety.md the catalogue: detection, threshold, reaction, clearing, test). Each fault is one
// bit of a 32-bit word: the latched word is what the board keeps across a watchdog reset
// (persistent_faults.hpp) and what telemetry reports. The CAN heartbeat carries bits 0..23 of the
// word as they are (can::Heartbeat::faults, can::kHeartbeatFaultBits), so there are at most 24
// faults: encoder_jump took bit 10 when the tick check was folded into `overrun` (both say "the
// control step did not run on time"), and tare_under_load took bit 14 when a tare the board's own
// solve or parameter check refuses (an internal failure no valid input provokes) was folded into
// `board_fault` with the code kBoardCodeTareRefused. The names are the ones the CAN protocol and
// the logs use; the table below is the one place that lists them.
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
  kFaultCalibrationFailed = 1u << 17, // the pose calibration ended without a fit in force: a target
                                      // not reached (or its window not taken) within its bound, or
                                      // the fit refused (conditioning, residual: something touched)
                                      // (pose_calibration.hpp, docs/calibration.md)
};
inline constexpr int kFaultCount = 18;
inline constexpr std::uint32_t kAllFaults = (1u << kFaultCount) - 1u;
// Every fault reaches the host as its own bit of the heartbeat (can::kHeartbeatFaultBits = 24).
inline constexpr int kCanFaultCount = 24;
static_assert(kFaultCount <= kCanFaultCount, "the heartbeat carries bits 0..23 of the fault word");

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
    {kFaultCalibrationFailed, "calibration_failed"},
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
