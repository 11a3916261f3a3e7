#pragma once
// The virtual STM32F405 (docs/virtual-board.md): the peripheral models at the chip's addresses,
// a virtual clock, and the register bus the drivers' `Reg` facade reaches on the host
// (drivers/stm32f4/registers/reg_host.hpp). Constructing one maps the chip's flash (1 MB at
// 0x0800 0000) and peripheral window (0x4000 0000 .. 0x4008 0000) into this process at their
// own addresses and attaches the bus, so the board's own code — `memory_map::at<T>(base)`,
// the flash reads of param_flash_f405.cpp — runs unchanged. One at a time per process.
//
// Time: every register access the code makes costs `cycles_per_access` core cycles at the
// SYSCLK the RCC model gives at that moment (a bounded poll loop then lasts what it would on the
// chip: 1,000,000 polls of HSERDY at HSI 16 MHz are 0.25 s); a test also advances the clock
// itself (advance_s). The models never look at the wall clock.
//
// Reset and power: when the IWDG reaches 0, or at a scheduled power cut, the core stops. The host
// cannot stop the C++ call it is in, so from then on the bus is dead — every write is dropped,
// every read gives 0 — until the test calls reset() or power_on(), which put every model back to
// its reset state (the flash memory and its write protection stay, as on the chip) and set the
// reset flags of RCC_CSR; the test then runs the board's code again from its start.
#include <cstdint>
#include <array>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "board/stm32f405/cortex_m4_host.hpp"
#include "drivers/stm32f4/registers/reg_host.hpp"
#include "sim_host/virtual_f405/adc_model.hpp"
#include "sim_host/virtual_f405/bxcan_model.hpp"
#include "sim_host/virtual_f405/core_model.hpp"
#include "sim_host/virtual_f405/dma_model.hpp"
#include "sim_host/virtual_f405/exti_model.hpp"
#include "sim_host/virtual_f405/flash_model.hpp"
#include "sim_host/virtual_f405/gpio_model.hpp"
#include "sim_host/virtual_f405/iwdg_model.hpp"
#include "sim_host/virtual_f405/peripheral.hpp"
#include "sim_host/virtual_f405/pwr_model.hpp"
#include "sim_host/virtual_f405/rcc_model.hpp"
#include "sim_host/virtual_f405/tim_model.hpp"
#include "sim_host/virtual_f405/usart_model.hpp"

namespace comanip::sim::vf405 {

struct VirtualF405Config {
  RccTiming rcc{};
  FlashTiming flash{};
  std::uint32_t lsi_Hz = 32'000;
  // Core cycles a register access stands for: a poll loop's load, test and branch.
  std::uint32_t cycles_per_access = 4;
};

class VirtualF405 final : public drivers::stm32f4::reg_host::Bus,
                          public board::cortex_m4::host::Core,
                          public AdcEnvironment,
                          public DmaBus {
 public:
  static constexpr std::uintptr_t kPeripheralBase = 0x40000000u;
  static constexpr std::uint32_t kPeripheralBytes = 0x80000u;  // APB1, APB2, AHB1 (RM0090 §2.3)
  static constexpr std::uint32_t kBlockBytes = 0x400u;         // each peripheral's boundary

  enum class ResetCause : std::uint8_t { kPowerOn, kIndependentWatchdog, kPin };

  explicit VirtualF405(const VirtualF405Config& config = {});
  ~VirtualF405() override;
  VirtualF405(const VirtualF405&) = delete;
  VirtualF405& operator=(const VirtualF405&) = delete;

  // The bus (reg_host::Bus).
  bool read(std::uintptr_t address, std::uint32_t& value) override;
  bool write(std::uintptr_t address, std::uint32_t value) override;

  // The core's registers and special instructions (board/stm32f405/cortex_m4_host.hpp).
  std::uint32_t core_read(std::uintptr_t address) override;
  void core_write(std::uintptr_t address, std::uint32_t value) override;
  void core_write_byte(std::uintptr_t address, std::uint8_t value) override;
  void set_primask(bool masked) override { core_.set_primask(masked); }
  std::uint32_t ipsr() override { return core_.ipsr(); }

  // Interrupts: the handler of each exception number (16 + IRQ for a device interrupt), called by
  // run_interrupts() for what the core model has pending and enabled, in priority order, each to
  // its end (no preemption inside a handler). Returns how many ran.
  using Handler = void (*)();
  void set_handler(unsigned exception, Handler handler) noexcept { handlers_[exception % handlers_.size()] = handler; }
  unsigned run_interrupts();
  // A test hook, no register: the next run of `exception`'s handler is stalled `cycles` core
  // clocks between its first and its second access (the board's control interrupt reads DWT_CYCCNT
  // first, so its own measurement of the step sees the stall), as a bus held by another master or
  // a flash stall would keep the core (docs/virtual-board.md, "Fault events": `overrun`).
  void stall_next_handler(unsigned exception, std::uint32_t cycles) noexcept {
    stall_exception_ = exception;
    stall_cycles_ = cycles;
  }
  // Exceptions taken that had no handler set.
  const std::vector<unsigned>& unhandled_exceptions() const noexcept { return unhandled_; }

  // The board's signals.
  // The outside world drives an input pin; an edge reaches EXTI on the pin's line if SYSCFG
  // routes that port to it (§9.2.3).
  void drive_pin(unsigned port, unsigned pin, PinLevel level);
  // The voltage on a pin (what its ADC channel converts in analog mode).
  void set_pin_volts(unsigned port, unsigned pin, double volts) noexcept { pin_volts_[port % 9u][pin % 16u] = volts; }
  // VDD: below the PVD level with PVDE set, EXTI line 16 gets its rising edge (the PVD interrupt).
  void set_vdd(double volts);
  // The update event of TIM1 and TIM8 (the board: one every control period, RCR + 1 half periods
  // of the centre-aligned counters), in the order the timers' counters would give it: preloads
  // applied, TIM8's TRGO (MMS = update) triggering the ADCs (EXTSEL 1110), the sequences
  // converted, the DMA streams filling the buffers and raising transfer complete. No counter is
  // stepped cycle by cycle: this is the period's end.
  void pwm_update();
  // TIM1's break input BKIN went active.
  void break_input() noexcept { tim1_.break_input(); }

  // Time.
  VirtualClock& clock() noexcept { return clock_; }
  double now_s() const noexcept { return clock_.now_s(); }
  void advance_s(double seconds) { advance(seconds_to_ps(seconds)); }
  void advance(Picoseconds dt);

  // The models (fault injection and what the tests read back).
  RccModel& rcc() noexcept { return rcc_; }
  PwrModel& pwr() noexcept { return pwr_; }
  FlashModel& flash() noexcept { return flash_; }
  IwdgModel& iwdg() noexcept { return iwdg_; }
  GpioModel& gpio(unsigned port) noexcept { return *gpio_[port]; }  // 0 = A .. 8 = I
  CoreModel& core() noexcept { return core_; }
  TimModel& tim(unsigned n) noexcept;  // 1..5, 8
  AdcModel& adc() noexcept { return adc_; }
  DmaModel& dma2() noexcept { return dma2_; }
  ExtiModel& exti() noexcept { return exti_; }
  SyscfgModel& syscfg() noexcept { return syscfg_; }
  UsartModel& usart1() noexcept { return usart1_; }
  BxCanModel& can1() noexcept { return can1_; }
  std::uint32_t dbgmcu(unsigned word) const noexcept { return dbgmcu_[word & 3u]; }

  // Reset and power (see the top of this file).
  bool running() const noexcept { return !stopped_; }
  bool reset_requested() const noexcept { return iwdg_fired_; }
  double reset_request_s() const noexcept { return ps_to_seconds(iwdg_fired_at_); }
  void schedule_power_cut_s(double at_s) noexcept { power_cut_at_ = seconds_to_ps(at_s); }
  // The power fails halfway through the `nth` word program from now (1: the next one).
  void schedule_power_cut_during_program(unsigned nth) noexcept {
    cut_at_program_ = flash_.programs_started() + nth;
  }
  bool power_failed() const noexcept { return power_cut_done_; }
  void reset(ResetCause cause);
  void power_on() { reset(ResetCause::kPowerOn); }

  // What the code did that RM0090 forbids or leaves undefined (peripheral.hpp).
  const std::vector<std::string>& violations() const noexcept { return violations_.all(); }
  // Addresses in the peripheral window the code touched where no model is (plain RAM there).
  const std::set<std::uintptr_t>& unmodelled_accesses() const noexcept { return unmodelled_; }
  unsigned bus_accesses() const noexcept { return accesses_; }

 private:
  struct Block {
    Peripheral* model = nullptr;
    const char* name = "";
    int gate = -1;  // -1 always clocked; else 0x100 * bus + bit (bus 0 AHB1, 1 APB1, 2 APB2)
  };
  void map(std::uintptr_t base, Peripheral* model, const char* name, int gate);
  bool clocked(const Block& b) noexcept;
  void step() noexcept;  // what is due at the clock's now: flash operations, IWDG, power cut
  void check_clock_rules() noexcept;
  void sync_core() noexcept;
  bool bus_cycle();  // one access's time and what is due; false if the core has stopped
  void access_time();  // one access's time on the clock (and a stall_next_handler stall due)
  // AdcEnvironment, DmaBus.
  double pin_volts(unsigned port, unsigned pin) override { return pin_volts_[port % 9u][pin % 16u]; }
  bool pin_analog(unsigned port, unsigned pin) override { return port < 9u && gpio_[port]->mode(pin) == 3u; }
  bool adc_dma_request(unsigned adc, std::uintptr_t data_address) override;
  std::uint32_t dma_read(std::uintptr_t address) override;

  VirtualF405Config config_;
  VirtualClock clock_;
  Violations violations_;
  std::uint32_t* flash_memory_;
  RccModel rcc_;
  PwrModel pwr_;
  FlashModel flash_;
  IwdgModel iwdg_;
  std::vector<std::unique_ptr<GpioModel>> gpio_;
  CoreModel core_;
  TimModel tim1_{TimModel::Kind::kAdvanced}, tim8_{TimModel::Kind::kAdvanced};
  TimModel tim2_{TimModel::Kind::kGeneral32}, tim3_{TimModel::Kind::kGeneral16}, tim4_{TimModel::Kind::kGeneral16},
      tim5_{TimModel::Kind::kGeneral32};
  AdcModel adc_;
  DmaModel dma2_;
  ExtiModel exti_;
  SyscfgModel syscfg_;
  UsartModel usart1_;
  BxCanModel can1_;
  std::uint32_t dbgmcu_[4] = {0, 0, 0, 0};
  double pin_volts_[9][16] = {};
  std::array<Handler, 16 + CoreModel::kIrqs> handlers_{};
  std::vector<unsigned> unhandled_;
  board::cortex_m4::host::Core* previous_core_ = nullptr;
  Picoseconds core_synced_ = 0;
  std::uint64_t core_remainder_ = 0;  // ps x Hz toward the next core clock
  std::vector<Block> blocks_;  // one per 1 KB of the peripheral window
  std::set<std::uintptr_t> unmodelled_;
  std::set<std::string> reported_;
  drivers::stm32f4::reg_host::Bus* previous_bus_ = nullptr;
  bool stopped_ = false;
  bool iwdg_fired_ = false;
  Picoseconds iwdg_fired_at_ = 0;
  Picoseconds power_cut_at_ = ~Picoseconds{0};
  bool power_cut_done_ = false;
  unsigned cut_at_program_ = 0;  // 0: none
  bool latency_ok_ = true, vos_ok_ = true;
  unsigned accesses_ = 0;
  unsigned stall_exception_ = 0;     // stall_next_handler's: 0 none
  std::uint32_t stall_cycles_ = 0;
  unsigned stalling_accesses_ = 0;   // accesses of the stalled handler's run so far (0: not running)
};

}  // namespace comanip::sim::vf405
