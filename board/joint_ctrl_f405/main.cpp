// The joint controller's image: bring-up, then the main loop around the control interrupt.
//
//   1. the fault latched before this reset (CPU fault or bring-up failure), if any
//   2. early_init: clock gates, every pin at its safe level, debug USART at HSI, banner
//   3. clock tree (HSE 8 MHz -> 168 MHz); a failure is latched and ends in safe_stop()
//   4. peripherals: PWM timers (outputs off), encoders, ADC/DMA sampling, control interrupt
//   5. the law's parameter set (reference_rcm_params() until the parameter store lands)
//   6. the control loop starts (TIM1 -> TIM8 -> ADCs -> DMA2 stream 0 interrupt at 10 kHz)
//   7. IWDG (100 ms nominal), then the main loop: tare service, watchdog, status on USART1
//
// Under QEMU's netduinoplus2 (no RCC, GPIO, timers, DMA, IWDG) the image prints its banner, then
// the clock tree's HSE wait times out: "bring-up failed: clock tree: HSE ready timeout", the fault
// is latched (kClockTree) and safe_stop() waits (README.md, "Under QEMU").
#include <cstdint>

#include "board/joint_ctrl_f405/board_io.hpp"
#include "board/joint_ctrl_f405/fault_latch.hpp"
#include "firmware/app/firmware_info.hpp"
#include "firmware/law/rcm_law.hpp"

namespace {

using comanip::board::BringUpResult;
using comanip::board::debug_write;
using comanip::board::debug_write_hex;
using comanip::board::debug_write_u32;
using comanip::board::FaultCode;

constexpr std::uint32_t kWatchdogTimeoutMs = 100;
constexpr std::uint32_t kStatusEverySteps = 50'000;  // 5 s

// The fault latched before this boot (0: none), until the application reports it.
volatile std::uint32_t g_boot_fault_code;

// The law's parameter set at boot, in static storage (a set is about 1 KB: not for the stack),
// built in place by the static constructors.
const comanip::law::RcmParams g_boot_params = comanip::law::reference_rcm_params();

void write_faults(std::uint32_t word) {
  debug_write_hex(word);
  for (const comanip::app::FaultInfo& f : comanip::app::kFaultTable) {
    if ((word & f.bit) != 0u) {
      debug_write(" ");
      debug_write(f.name);
    }
  }
}

[[noreturn]] void bring_up_failed(const BringUpResult& r, FaultCode code) {
  debug_write("bring-up failed: ");
  debug_write(comanip::board::bring_up_step_name(r.step));
  debug_write(": ");
  debug_write(comanip::drivers::stm32f4::to_string(r.error));
  debug_write(" (fault ");
  debug_write_u32(static_cast<std::uint32_t>(code));
  debug_write(" latched, safe state)\r\n");
  comanip::board::latch_fault(code, 0, r.detail());
  comanip::board::safe_stop();
}

void write_status(const comanip::app::JointController& app) {
  const comanip::board::CycleStats c = comanip::board::cycle_stats();
  debug_write("state ");
  debug_write(comanip::app::state_name(app.state()));
  debug_write(" faults ");
  write_faults(app.faults());
  debug_write(" | step cycles min ");
  debug_write_u32(c.min_cycles);
  debug_write(" mean ");
  debug_write_u32(c.mean_cycles);
  debug_write(" max ");
  debug_write_u32(c.max_cycles);
  debug_write(" overruns ");
  debug_write_u32(c.overruns);
  debug_write("\r\n");
}

}  // namespace

int main() {
  comanip::board::FaultRecord boot_fault{};
  const bool had_fault = comanip::board::latched_fault(boot_fault);
  g_boot_fault_code = had_fault ? boot_fault.code : 0u;

  const BringUpResult early = comanip::board::early_init();
  const comanip::app::FirmwareInfo& info = comanip::app::firmware_info();
  debug_write("comanip ");
  debug_write(info.board);
  debug_write(" ");
  debug_write(info.version);
  debug_write(" ");
  debug_write(info.git);
  debug_write(" built ");
  debug_write(info.build_time);
  debug_write("\r\n");
  if (!early.ok()) bring_up_failed(early, FaultCode::kPeripheral);
  if (had_fault) {
    debug_write("fault latched before this reset: code ");
    debug_write_u32(boot_fault.code);
    debug_write(" exception ");
    debug_write_u32(boot_fault.exception);
    debug_write(" pc ");
    debug_write_hex(boot_fault.pc);
    debug_write(" cfsr ");
    debug_write_hex(boot_fault.cfsr);
    debug_write("\r\n");
  }
  comanip::app::JointController& app = comanip::board::controller();
  if (app.faults() != 0u) {
    debug_write("application faults latched before this reset: ");
    write_faults(app.faults());
    debug_write("\r\n");
  }

  const BringUpResult clocks = comanip::board::bring_up_clocks();
  if (!clocks.ok()) bring_up_failed(clocks, FaultCode::kClockTree);
  debug_write("clock tree: 168 MHz from HSE\r\n");
  const BringUpResult peripherals = comanip::board::bring_up_peripherals();
  if (!peripherals.ok()) bring_up_failed(peripherals, FaultCode::kPeripheral);

  if (app.configure(g_boot_params)) comanip::board::halt(FaultCode::kStartup);
  if (app.config_problem() != nullptr) comanip::board::halt(FaultCode::kStartup);
  if (had_fault) app.report_board_fault(boot_fault.code);

  comanip::board::start_control_loop();
  const BringUpResult wd = comanip::board::start_watchdog(kWatchdogTimeoutMs);
  if (!wd.ok()) bring_up_failed(wd, FaultCode::kWatchdog);
  debug_write("control loop running\r\n");

  // Main loop: everything slow. The board's own fault record is forgotten once the application
  // has reported it and the operator cleared it.
  enum class BoardRecord { kNone, kReported, kSeen } board_record = had_fault ? BoardRecord::kReported : BoardRecord::kNone;
  comanip::app::State last_state = app.state();
  std::uint32_t last_faults = app.faults();
  std::uint32_t next_status = kStatusEverySteps;
  for (;;) {
    app.service();
    if (app.watchdog_may_feed()) comanip::board::feed_watchdog();

    const std::uint32_t faults = app.faults();
    if (board_record == BoardRecord::kReported && (faults & comanip::app::kFaultBoard) != 0u) {
      board_record = BoardRecord::kSeen;
    } else if (board_record == BoardRecord::kSeen && (faults & comanip::app::kFaultBoard) == 0u) {
      comanip::board::clear_latched_fault();
      board_record = BoardRecord::kNone;
    }

    const std::uint32_t steps = app.steps();
    comanip::board::set_led(app.state() == comanip::app::State::kArmed || (steps / 5000u) % 2u == 0u);
    if (app.state() != last_state || faults != last_faults || static_cast<std::int32_t>(steps - next_status) >= 0) {
      last_state = app.state();
      last_faults = faults;
      next_status = steps + kStatusEverySteps;
      write_status(app);
    }
  }
}
