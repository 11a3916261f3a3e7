#pragma once
// Fault events (docs/scenarios.md, `[[faults]]`) injected where they happen on the hardware, at
// the pins, counters and interrupt lines of the virtual STM32F405 (docs/virtual-board.md, "Fault
// events"), for F405Rig (f405_rig.hpp). The law-level rig injects the same events into the raw
// sample and the BoardInputs it hands the application (sim_host/runner/fault_injection.hpp); here
// the board's own code (board_io.cpp's control interrupt, its EXTI2 and SysTick handlers, can_link)
// has to turn each into the application's inputs as on the bench. Each kind:
//   sensor_saturation, cable_off, gauge_stuck, sensor_frozen: the gauges' analogue inputs (the pins
//       of board_wiring.hpp, README pin table) at a rail (VREF+ or 0 V), at VREF+/2 (a divider to
//       mid-range), or holding the voltage of the event's first sample;
//   sensor_offset, joint_push, winding_short, bus_undervoltage: the plant, as the law-level rig does
//       (its own code, FaultInjection::apply_to_plant): the bus reaches the board through PF10's
//       ADC channel, the offset through the gauges' voltages;
//   encoder_jump: the joint's encoder timer (TIM2..TIM5) counts the jump as spurious quadrature
//       edges, once (its CNT keeps the offset);
//   driver_fault: the joint's nFAULT input (PG3..PG6) low, and TIM1's BKIN (PE15, the wired-OR of
//       every nFAULT and the e-stop loop) active, each period while the fault lasts (the break is a
//       level: BIF cannot be cleared while it is active, RM0090 §17.4.5);
//   estop: the e-stop input PG2 high (the loop open: its rising edge reaches EXTI line 2), TIM1's
//       BKIN active, and the brake coil cut by the e-stop contacts (README, "The e-stop path");
//   missed_interrupts: DMA2 stream 0's request (the control interrupt, IRQ 56) held pending for
//       `count` periods (CoreModel::hold): the timers run on, the conversions complete, SysTick
//       (the stall monitor) is still taken;
//   overrun: the control interrupt's run in the event's period stalled by 15,500 core clocks
//       (VirtualF405::stall_next_handler), past the board's PWM deadline, so its own DWT measure
//       flags the overrun for the next step;
//   host_silence: the host's heartbeats on the virtual bxCAN bus (F405Rig::enable_can) stop.
// The reports (when the expected fault latched) are kept by a FaultInjection given every event,
// as the law-level rig's are, so that the summary's lines are the same.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "sim_host/plant/rcm_plant.hpp"
#include "sim_host/runner/fault_injection.hpp"
#include "sim_host/virtual_f405/virtual_f405.hpp"

namespace comanip::sim {

struct F405Wiring;

class F405FaultInjection {
 public:
  // The stall that makes the control interrupt overrun: more than the board's PWM deadline
  // (board_io.cpp's kPwmDeadlineCycles, asserted within 15,000..15,400 cycles) and less than a
  // period (16,800 cycles at 168 MHz), so that the next entry is one period after this one.
  static constexpr std::uint32_t kOverrunStallCycles = 15'500;

  F405FaultInjection() = default;
  explicit F405FaultInjection(std::vector<FaultEvent> events);

  bool empty() const { return events_.empty(); }
  bool has_host() const { return reports_.has_host(); }

  // The period that starts at scenario time t, before the sample: the plant's kinds; the digital
  // inputs (e-stop, nFAULT, BKIN).
  void before_sample(double t, RcmPlant& plant, vf405::VirtualF405& vm);
  // After the rig has put the plant's sample on the analogue pins (`gauge_volts`: what it put on
  // each gauge's pin, sensor 1 then 2): the sensor kinds' pins.
  void on_analogue_pins(double t, const std::array<std::array<double, 6>, 2>& gauge_volts, vf405::VirtualF405& vm);
  // After the rig has counted the plant's encoder edges: the jumps due.
  void on_encoders(double t, const F405Wiring& wiring, vf405::VirtualF405& vm);
  // Before the period's update event and interrupts: the control interrupt held or stalled.
  void before_interrupts(double t, vf405::VirtualF405& vm);
  // Whether the e-stop loop is open at t (its contacts cut the brake coil).
  bool estop_open(double t) const;
  // Whether the host sends a heartbeat in the period at t (FaultInjection::host_sends).
  bool host_sends(double t, double period_s) { return reports_.host_sends(t, period_s); }
  // After the period: the application's latched word if a step ran in it; whether the board's
  // stall monitor cut the bridges in it (F405Rig: TIM1's MOE cleared in a period without a
  // control step, by SysTick, the one handler then taken that cuts them).
  void after_period(double t, bool stepped, std::uint32_t latched_faults, bool stall_cut);

  const FaultInjection& reports() const { return reports_; }

 private:
  std::vector<FaultEvent> events_;
  FaultInjection reports_;  // every event: the reports, the host's heartbeats
  FaultInjection plant_;    // the plant's kinds only: applied as the law-level rig does
  std::vector<bool> started_;
  std::vector<std::array<std::array<double, 6>, 2>> held_volts_;
  std::vector<std::uint32_t> missed_;
  bool stall_reported_ = false;
  bool bkin_active_ = false;
};

}  // namespace comanip::sim
