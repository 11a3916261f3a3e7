// The board's own glue (board/joint_ctrl_f405/board_io.cpp, unmodified) on the virtual STM32F405:
// bring-up reaching ok with no rule violation; the control interrupt mapping the DMA buffers onto
// the application's sample and its duties onto the legs of each bridge, both against the README's
// pin table (board_wiring.hpp), and a swapped channel in a copy of the table caught; the stall
// monitor, the PVD, the e-stop edge and TIM1's break input with the board's reaction asserted
// (docs/safety.md's expectations: outputs safe, the fault latched with its code).
//
// What the application receives and returns is observed at the one call between the two,
// JointController::step, through a link seam (-Wl,--wrap, tests/virtual_f405/CMakeLists.txt): the
// wrapper records the sample and the inputs, calls the real step, and returns its outputs, or
// outputs the test chose (the duties whose compares the test then checks).
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "board/joint_ctrl_f405/board_io.hpp"
#include "board/joint_ctrl_f405/pin_map.hpp"
#include "board/stm32f405/fault_latch.hpp"
#include "drivers/stm32f4/adc_sampling.hpp"
#include "firmware/app/faults.hpp"
#include "drivers/stm32f4/gpio.hpp"
#include "drivers/stm32f4/peripheral_clocks.hpp"
#include "drivers/stm32f4/registers/memory_map.hpp"
#include "sim_host/virtual_f405/virtual_f405.hpp"
#include "sim_host/board_f405/board_wiring.hpp"

extern "C" void SysTick_Handler() noexcept;
extern "C" void PVD_IRQHandler() noexcept;
extern "C" void EXTI2_IRQHandler() noexcept;

namespace {

namespace app = comanip::app;
namespace board = comanip::board;
namespace d = comanip::drivers::stm32f4;
namespace mm = comanip::drivers::stm32f4::memory_map;
namespace pins = comanip::board::pins;
namespace w = comanip::sim::wiring;
using comanip::sim::vf405::PinLevel;
using comanip::sim::vf405::VirtualF405;

struct StepSeam {
  unsigned calls = 0;
  app::Sample sample{};
  app::BoardInputs inputs{};
  bool override_outputs = false;
  app::BoardOutputs outputs{};
};
StepSeam g_seam;

}  // namespace

// JointController::step(const Sample&, const BoardInputs&), mangled: the member's `this` first.
extern "C" app::BoardOutputs __real__ZN7comanip3app15JointController4stepERKNS_3law9RawSampleILi4EEERKNS0_11BoardInputsE(
    app::JointController* self, const app::Sample& s, const app::BoardInputs& in);
extern "C" app::BoardOutputs __wrap__ZN7comanip3app15JointController4stepERKNS_3law9RawSampleILi4EEERKNS0_11BoardInputsE(
    app::JointController* self, const app::Sample& s, const app::BoardInputs& in) {
  g_seam.sample = s;
  g_seam.inputs = in;
  ++g_seam.calls;
  const app::BoardOutputs out =
      __real__ZN7comanip3app15JointController4stepERKNS_3law9RawSampleILi4EEERKNS0_11BoardInputsE(self, s, in);
  return g_seam.override_outputs ? g_seam.outputs : out;
}

namespace {

constexpr unsigned kG = 6;  // port G
constexpr unsigned kControlException = 16 + 56, kPvdException = 16 + 1, kEstopException = 16 + 8;

void set_handlers(VirtualF405& vm) {
  vm.set_handler(15, SysTick_Handler);
  vm.set_handler(kControlException, DMA2_Stream0_IRQHandler);
  vm.set_handler(kPvdException, PVD_IRQHandler);
  vm.set_handler(kEstopException, EXTI2_IRQHandler);
}

void bring_up(VirtualF405& vm) {
  set_handlers(vm);
  ASSERT_TRUE(board::early_init().ok());
  ASSERT_TRUE(board::bring_up_clocks().ok());
  ASSERT_TRUE(board::bring_up_peripherals().ok());
  ASSERT_TRUE(board::bring_up_supply_monitor().ok());
}

// One control period: 100 µs of virtual time, the timers' update (TRGO, the conversions, the DMA),
// and the interrupts that are then pending.
unsigned control_period(VirtualF405& vm) {
  vm.advance_s(1e-4);
  vm.pwm_update();
  return vm.run_interrupts();
}

void put_wiring_voltages(VirtualF405& vm) {
  for (const w::PinName p : w::kSensor1) vm.set_pin_volts(p.port, p.pin, w::volts_for(p));
  for (const w::PinName p : w::kSensor2) vm.set_pin_volts(p.port, p.pin, w::volts_for(p));
  for (const w::PinName p : w::kCurrents) vm.set_pin_volts(p.port, p.pin, w::volts_for(p));
  vm.set_pin_volts(w::kBus.port, w::kBus.pin, w::volts_for(w::kBus));
}

// The sample against the wiring: one line per field that differs.
std::vector<std::string> sample_mismatches(const std::array<std::uint16_t, 6>& s1, const std::array<std::uint16_t, 6>& s2,
                                           const std::array<std::uint16_t, 4>& currents, std::uint16_t bus) {
  std::vector<std::string> e;
  for (std::size_t g = 0; g < 6; ++g) {
    if (s1[g] != w::counts_for(w::kSensor1[g])) e.push_back("sensor 1 gauge " + std::to_string(g) + ": " + std::to_string(s1[g]));
    if (s2[g] != w::counts_for(w::kSensor2[g])) e.push_back("sensor 2 gauge " + std::to_string(g) + ": " + std::to_string(s2[g]));
  }
  for (std::size_t j = 0; j < 4; ++j) {
    if (currents[j] != w::counts_for(w::kCurrents[j])) e.push_back("motor current " + std::to_string(j) + ": " + std::to_string(currents[j]));
  }
  if (bus != w::counts_for(w::kBus)) e.push_back("bus voltage: " + std::to_string(bus));
  return e;
}

// ---- bring-up --------------------------------------------------------------------------------

TEST(VirtualBoardIo, BringUpReachesOkWithNoRuleViolation) {
  VirtualF405 vm;
  bring_up(vm);
  EXPECT_TRUE(vm.violations().empty()) << vm.violations().front();
  EXPECT_TRUE(vm.unmodelled_accesses().empty());
  EXPECT_EQ(vm.rcc().hclk_Hz(), 168'000'000u);
  // README's peripheral table: TIM1 and TIM8 centre-aligned, ARR 4200, RCR 3, outputs off until armed.
  for (unsigned t : {1u, 8u}) {
    EXPECT_EQ(vm.tim(t).active_period(), 4200u) << "TIM" << t;
    EXPECT_EQ(vm.tim(t).repetition(), 3u) << "TIM" << t;
    EXPECT_TRUE(vm.tim(t).centre_aligned()) << "TIM" << t;
    EXPECT_FALSE(vm.tim(t).main_output_enabled()) << "TIM" << t;
    EXPECT_FALSE(vm.tim(t).running()) << "TIM" << t;
  }
  for (unsigned t : {2u, 3u, 4u, 5u}) EXPECT_TRUE(vm.tim(t).running()) << "encoder TIM" << t;
  EXPECT_TRUE(vm.dma2().enabled(0));
  EXPECT_TRUE(vm.dma2().enabled(1));
  EXPECT_EQ(vm.dma2().items(0), 6u);  // six gauge pairs
  EXPECT_EQ(vm.dma2().items(1), 5u);  // four currents and the bus
  // NVIC (board_io.cpp's priorities, RM0090 Table 61's IRQ numbers): the control interrupt and
  // the e-stop at 1, the PVD at 0.
  EXPECT_TRUE(vm.core().enabled(56));
  EXPECT_EQ(vm.core().priority(56), 0x10u);
  EXPECT_TRUE(vm.core().enabled(8));
  EXPECT_EQ(vm.core().priority(8), 0x10u);
  EXPECT_TRUE(vm.core().enabled(1));
  EXPECT_EQ(vm.core().priority(1), 0x00u);
  // BOR level 3 in the option bytes: BOR_LEV = 00 (RM0090 §3.7.1), programmed once.
  EXPECT_EQ((vm.flash().option_bytes() >> 2) & 3u, 0u);
  EXPECT_EQ(vm.flash().option_programs(), 1u);
  // USART1 at 115200 Bd from PCLK2 84 MHz: BRR = 84e6 / 115200 = 729.2 -> 729 (§30.3.4).
  EXPECT_EQ(vm.usart1().brr(), 729u);
  board::debug_write("boot ok\r\n");
  EXPECT_EQ(vm.usart1().text(), "boot ok\r\n");
  // The safety pins at their bring-up levels: gate drivers on (every low side on), brake engaged.
  EXPECT_EQ(vm.gpio(kG).level(pins::kGateEnable.pin), PinLevel::kHigh);
  EXPECT_EQ(vm.gpio(kG).level(pins::kBrakeRelease.pin), PinLevel::kLow);
}

TEST(VirtualBoardIo, StartControlLoopStartsTim1AndTim8InStep) {
  VirtualF405 vm;
  bring_up(vm);
  board::start_control_loop();
  EXPECT_TRUE(vm.tim(1).running());
  EXPECT_TRUE(vm.tim(8).running());  // through ITR0 = TIM1's TRGO (MMS = enable)
  EXPECT_EQ(control_period(vm), 1u);
  EXPECT_EQ(g_seam.calls, 1u);
  EXPECT_TRUE(vm.violations().empty()) << vm.violations().front();
}

// ---- the sample ------------------------------------------------------------------------------

TEST(VirtualBoardIo, TheControlInterruptMapsEachPinOntoItsSampleField) {
  VirtualF405 vm;
  bring_up(vm);
  board::start_control_loop();
  put_wiring_voltages(vm);
  vm.drive_pin(kG, pins::kEstop.pin, PinLevel::kLow);  // the loop closed
  const std::array<std::int64_t, 4> edges{1000, -300, 4100, 70000};
  for (std::size_t j = 0; j < 4; ++j) vm.tim(w::kEncoderTimer[j]).count(edges[j]);
  g_seam = {};
  ASSERT_EQ(control_period(vm), 1u);
  ASSERT_EQ(g_seam.calls, 1u);
  const app::Sample& s = g_seam.sample;
  const auto errors = sample_mismatches(s.sensor1_counts, s.sensor2_counts, s.motor_current_counts, s.bus_voltage_counts);
  EXPECT_TRUE(errors.empty()) << errors.front();
  // Encoders: TIM3 and TIM4 count 16 bits, so -300 is 65236 and 70000 wraps to 4464 (TIM5: 32).
  EXPECT_EQ(s.encoder_counts[0], 1000u);
  EXPECT_EQ(s.encoder_counts[1], 65536u - 300u);
  EXPECT_EQ(s.encoder_counts[2], 4100u);
  EXPECT_EQ(s.encoder_counts[3], 70000u);
  EXPECT_FALSE(g_seam.inputs.estop);
  EXPECT_EQ(g_seam.inputs.driver_fault_mask, 0u);
  EXPECT_TRUE(vm.violations().empty()) << vm.violations().front();
}

// The same path with a copy of the board's channel tables: configure_sampling and unpack_frame
// as board_io.cpp calls them, checked against the README's wiring.
std::vector<std::string> wiring_errors(const std::array<std::uint8_t, 6>& sensor1, const std::array<std::uint8_t, 6>& sensor2,
                                       const std::array<std::uint8_t, 5>& adc3) {
  alignas(4) static volatile std::uint32_t dual[6];
  alignas(4) static volatile std::uint16_t adc3_buffer[5];
  VirtualF405 vm;
  d::enable_joint_controller_clocks(mm::at<d::RccRegs>(mm::kRcc));
  for (const d::PinSpec& p : pins::kPinMap) (void)d::configure_pin(mm::at<d::GpioRegs>(d::gpio_base(p.port)), p.pin, p.config);
  d::SamplingConfig c{};
  c.sensor1_channels = sensor1;
  c.sensor2_channels = sensor2;
  c.adc3_channels = adc3;
  c.dual_buffer_address = static_cast<std::uint32_t>(reinterpret_cast<std::uintptr_t>(&dual[0]));
  c.adc3_buffer_address = static_cast<std::uint32_t>(reinterpret_cast<std::uintptr_t>(&adc3_buffer[0]));
  if (d::configure_sampling(mm::at<d::AdcCommonRegs>(mm::kAdcCommon), mm::at<d::AdcRegs>(mm::kAdc1),
                            mm::at<d::AdcRegs>(mm::kAdc2), mm::at<d::AdcRegs>(mm::kAdc3),
                            mm::at<d::DmaRegs>(mm::kDma2), c) != d::DriverError::kOk) {
    return {"configure_sampling refused the tables"};
  }
  put_wiring_voltages(vm);
  vm.adc().trigger(14);  // TIM8 TRGO
  const d::AdcFrame f = d::unpack_frame(dual, adc3_buffer);
  return sample_mismatches(f.sensor1_counts, f.sensor2_counts, f.motor_current_counts, f.bus_voltage_counts);
}

TEST(VirtualBoardIo, TheBoardsChannelTablesMatchTheReadmeWiring) {
  const auto errors = wiring_errors(pins::kSensor1Channels, pins::kSensor2Channels, pins::kAdc3Channels);
  EXPECT_TRUE(errors.empty()) << errors.front();
}

TEST(VirtualBoardIo, ASwappedChannelInACopyOfTheTableIsCaught) {
  std::array<std::uint8_t, 6> sensor1 = pins::kSensor1Channels;
  std::swap(sensor1[2], sensor1[3]);
  const auto e1 = wiring_errors(sensor1, pins::kSensor2Channels, pins::kAdc3Channels);
  ASSERT_EQ(e1.size(), 2u);
  EXPECT_EQ(e1[0].rfind("sensor 1 gauge 2", 0), 0u) << e1[0];
  EXPECT_EQ(e1[1].rfind("sensor 1 gauge 3", 0), 0u) << e1[1];
  std::array<std::uint8_t, 5> adc3 = pins::kAdc3Channels;
  std::swap(adc3[3], adc3[4]);  // motor 4's current and the bus
  const auto e2 = wiring_errors(pins::kSensor1Channels, pins::kSensor2Channels, adc3);
  ASSERT_EQ(e2.size(), 2u);
  EXPECT_EQ(e2[0].rfind("motor current 3", 0), 0u) << e2[0];
  EXPECT_EQ(e2[1].rfind("bus voltage", 0), 0u) << e2[1];
}

// ---- the duties --------------------------------------------------------------------------------

TEST(VirtualBoardIo, TheApplicationsDutiesLandOnTheLegsOfEachBridge) {
  VirtualF405 vm;
  bring_up(vm);
  board::start_control_loop();
  put_wiring_voltages(vm);
  vm.drive_pin(kG, pins::kEstop.pin, PinLevel::kLow);
  const std::array<float, 4> duty{0.5f, -0.25f, 0.75f, -1.0f};
  g_seam = {};
  g_seam.override_outputs = true;
  g_seam.outputs.motor_enable = true;
  g_seam.outputs.safe_state = false;
  g_seam.outputs.brake_engaged = false;
  g_seam.outputs.duty = duty;
  ASSERT_EQ(control_period(vm), 1u);
  vm.pwm_update();  // the preloaded compares reach the counters at the next update
  EXPECT_TRUE(vm.tim(1).main_output_enabled());
  EXPECT_TRUE(vm.tim(8).main_output_enabled());
  EXPECT_EQ(vm.gpio(kG).level(pins::kGateEnable.pin), PinLevel::kHigh);
  EXPECT_EQ(vm.gpio(kG).level(pins::kBrakeRelease.pin), PinLevel::kHigh);  // released
  // Unipolar PWM (pin_map.hpp, README "H-bridges"): leg A high (1 + d)/2 of the period, leg B
  // (1 - d)/2, so the motor sees d V_bus on average; one compare count is 1/4200 of the period.
  constexpr double kCount = 1.0 / 4200.0;
  for (std::size_t j = 0; j < 4; ++j) {
    const w::LegName a = w::kLegs[j][0], b = w::kLegs[j][1];
    const double leg_a = vm.tim(a.timer).output_duty(a.channel - 1u);
    const double leg_b = vm.tim(b.timer).output_duty(b.channel - 1u);
    const double dj = static_cast<double>(duty[j]);
    EXPECT_NEAR(leg_a, (1.0 + dj) / 2.0, kCount) << "motor " << j << " leg A";
    EXPECT_NEAR(leg_b, (1.0 - dj) / 2.0, kCount) << "motor " << j << " leg B";
    EXPECT_NEAR(leg_a - leg_b, dj, 2.0 * kCount) << "motor " << j;
  }
  EXPECT_TRUE(vm.violations().empty()) << vm.violations().front();
}

// ---- supervision -------------------------------------------------------------------------------

void arm_outputs(VirtualF405& vm) {
  board::start_control_loop();
  put_wiring_voltages(vm);
  vm.drive_pin(kG, pins::kEstop.pin, PinLevel::kLow);
  g_seam = {};
  g_seam.override_outputs = true;
  g_seam.outputs.motor_enable = true;
  g_seam.outputs.safe_state = false;
  g_seam.outputs.brake_engaged = false;
  g_seam.outputs.duty = {0.2f, 0.2f, 0.2f, 0.2f};
  control_period(vm);
  ASSERT_TRUE(vm.tim(1).main_output_enabled());
  ASSERT_TRUE(vm.tim(8).main_output_enabled());
}

TEST(VirtualBoardIo, AStalledControlInterruptCutsTheBridgesWithinTwoSysTickPeriods) {
  VirtualF405 vm;
  bring_up(vm);
  arm_outputs(vm);
  board::start_stall_monitor();
  EXPECT_EQ(vm.core().systick_reload(), 167'999u);  // 1 kHz from 168 MHz
  // Steps keep coming for 3 ms: the monitor sees progress at each check.
  for (int k = 0; k < 30; ++k) control_period(vm);
  EXPECT_TRUE(vm.tim(1).main_output_enabled());
  board::FaultRecord r{};
  EXPECT_FALSE(board::latched_fault(r));
  // Then none (no update event, no DMA): time runs in 10 µs steps, each interrupt taken as it
  // becomes pending; within two SysTick periods of the last step the outputs are cut.
  double cut_after_s = -1.0;
  for (int k = 1; k <= 250 && cut_after_s < 0.0; ++k) {
    vm.advance_s(1e-5);
    vm.run_interrupts();
    if (!vm.tim(1).main_output_enabled()) cut_after_s = k * 1e-5;
  }
  ASSERT_GT(cut_after_s, 0.0);
  EXPECT_LE(cut_after_s, 2.0e-3 + 1e-5);  // stall_monitor.hpp's bound: 2 / 1 kHz
  EXPECT_GT(cut_after_s, 0.0);
  EXPECT_FALSE(vm.tim(8).main_output_enabled());
  EXPECT_EQ(vm.gpio(kG).level(pins::kBrakeRelease.pin), PinLevel::kLow);  // brake engaged
  ASSERT_TRUE(board::latched_fault(r));
  EXPECT_EQ(r.code, static_cast<std::uint32_t>(board::FaultCode::kControlStalled));
  EXPECT_EQ(r.exception, 15u);  // latched in SysTick
  EXPECT_TRUE(vm.unhandled_exceptions().empty());
  // If the interrupt resumes, the application latches the reported board fault at its first
  // step and its own outputs keep the bridges off (stall_monitor.hpp).
  g_seam.override_outputs = false;
  control_period(vm);
  EXPECT_NE(comanip::board::controller().faults() & app::kFaultBoard, 0u);
  EXPECT_FALSE(vm.tim(1).main_output_enabled());
}

TEST(VirtualBoardIo, PvdInterruptPutsTheOutputsSafeAndLatchesBrownOut) {
  VirtualF405 vm;
  bring_up(vm);
  arm_outputs(vm);
  vm.set_vdd(3.3);
  EXPECT_FALSE(vm.core().pending(1));
  vm.set_vdd(2.6);  // below PVD level 7 (2.92 V falling)
  EXPECT_TRUE(vm.core().pending(1));
  EXPECT_EQ(vm.run_interrupts(), 1u);
  EXPECT_FALSE(vm.tim(1).main_output_enabled());
  EXPECT_FALSE(vm.tim(8).main_output_enabled());
  EXPECT_EQ(vm.gpio(kG).level(pins::kGateEnable.pin), PinLevel::kHigh);  // low sides on: braking
  EXPECT_EQ(vm.gpio(kG).level(pins::kBrakeRelease.pin), PinLevel::kLow);
  EXPECT_FALSE(vm.exti().pending(16));  // the handler cleared its line
  board::FaultRecord r{};
  ASSERT_TRUE(board::latched_fault(r));
  EXPECT_EQ(r.code, 14u);  // FaultCode::kBrownOut
  EXPECT_EQ(r.exception, 17u);  // 16 + PVD's IRQ 1
  g_seam.override_outputs = false;
  control_period(vm);
  EXPECT_NE(comanip::board::controller().faults() & app::kFaultBoard, 0u);  // reported to the application
}

TEST(VirtualBoardIo, TheEstopEdgeStopsBothTimersAtOnce) {
  VirtualF405 vm;
  bring_up(vm);
  arm_outputs(vm);
  vm.drive_pin(kG, pins::kEstop.pin, PinLevel::kHigh);  // the loop opens: PG2 rising, EXTI line 2
  EXPECT_TRUE(vm.core().pending(8));
  EXPECT_EQ(vm.run_interrupts(), 1u);
  EXPECT_FALSE(vm.tim(1).main_output_enabled());
  EXPECT_FALSE(vm.tim(8).main_output_enabled());
  EXPECT_FALSE(vm.exti().pending(2));
}

TEST(VirtualBoardIo, ADmaTransferErrorReachesTheApplicationAsAnOverrun) {
  VirtualF405 vm;
  bring_up(vm);
  arm_outputs(vm);
  EXPECT_FALSE(g_seam.inputs.overrun);
  const unsigned calls = g_seam.calls;
  vm.dma2().inject_transfer_error(0);  // TEIF with TEIE: the control interrupt's own line
  EXPECT_TRUE(vm.core().pending(56));
  EXPECT_EQ(vm.run_interrupts(), 1u);
  ASSERT_EQ(g_seam.calls, calls + 1u);
  EXPECT_TRUE(g_seam.inputs.overrun);
  EXPECT_EQ(vm.dma2().flags(0) & (1u << 3), 0u);  // the handler cleared TEIF
  EXPECT_FALSE(vm.dma2().enabled(0));              // and the stream stays off (RM0090 §10.3.16)
}

TEST(VirtualBoardIo, Tim1BreakInputIsReportedAsADriverFaultOfMotors1And2) {
  VirtualF405 vm;
  bring_up(vm);
  arm_outputs(vm);
  vm.break_input();  // BKIN low: the hardware clears MOE at once
  EXPECT_FALSE(vm.tim(1).main_output_enabled());
  control_period(vm);
  EXPECT_EQ(g_seam.inputs.driver_fault_mask & 0x3u, 0x3u);
  control_period(vm);  // BIF was cleared by the handler: reported once
  EXPECT_EQ(g_seam.inputs.driver_fault_mask & 0x3u, 0x0u);
}

}  // namespace
