// The joint-controller image as it stands before the drivers: no clocks (the core runs from the
// 16 MHz HSI it resets to), no peripherals. It brings the control law up exactly as the board
// will (static storage, the reference parameter set staged, validated and committed, encoders
// referenced) and then steps it forever on a synthetic sample, so that the cross build compiles,
// links and sizes the real control path. The step's duties go to volatile sinks a debugger can
// read and the optimiser must keep.
#include <cstddef>
#include <cstdint>

#include "board/joint_ctrl_f405/fault_latch.hpp"
#include "firmware/law/rcm_law.hpp"

namespace {

using comanip::law::RcmLaw;
constexpr auto kJoints = static_cast<std::size_t>(RcmLaw::n);

// Synthetic ADC counts (12-bit, 3.3 V reference): the gauges at mid-rail read zero wrench after
// the reference tare (bias 1.65 V); the current sensors' zero is 2048 counts; the bus voltage is
// 24 V behind ADC3's 1:11 divider: 24 / (3.3 * 11 / 4096) = 2708.2 counts.
constexpr std::uint16_t kGaugeMidRail = 2048;
constexpr std::uint16_t kCurrentZero = 2048;
constexpr std::uint16_t kBus24V = 2708;

// The law in static storage (it must never be on the heap, and is too large for the stack).
// Here in .bss; it moves to .control_state (CCM) with [[gnu::section(".control_state")]] once
// the emulated variant links with linker/stm32f405xg_state_in_sram.ld.
RcmLaw g_law;

volatile float g_duty_sink[kJoints];
volatile std::uint32_t g_status_sink;
volatile std::uint32_t g_tick_sink;
// The fault latched before this boot (0: none), until the application reports it over CAN.
volatile std::uint32_t g_boot_fault_code;

RcmLaw::Sample synthetic_sample() {
  RcmLaw::Sample s{};
  s.sensor1_counts.fill(kGaugeMidRail);
  s.sensor2_counts.fill(kGaugeMidRail);
  s.encoder_counts.fill(0);
  s.motor_current_counts.fill(kCurrentZero);
  s.bus_voltage_counts = kBus24V;
  s.tick = 0;
  return s;
}

}  // namespace

int main() {
  using comanip::board::FaultCode;
  comanip::board::FaultRecord boot_fault{};
  g_boot_fault_code = comanip::board::latched_fault(boot_fault) ? boot_fault.code : 0u;

  if (g_law.stage(comanip::law::reference_rcm_params()) || !g_law.commit()) {
    comanip::board::halt(FaultCode::kStartup);
  }

  RcmLaw::Sample sample = synthetic_sample();
  // Joint positions at the reference: three rotations (rad), then the insertion (m).
  g_law.reset(sample, RcmLaw::JointVector(0.0f, 0.2f, 0.0f, 0.08f));

  for (;;) {
    ++sample.tick;
    const RcmLaw::Out out = g_law.step(sample);
    for (std::size_t j = 0; j < kJoints; ++j) g_duty_sink[j] = out.duty[j];
    g_status_sink = out.telemetry.status;
    g_tick_sink = out.telemetry.tick;
  }
}
