#include "sim_host/virtual_f405/virtual_f405.hpp"

#include <sys/mman.h>
#include <sys/personality.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <initializer_list>
#include <iterator>
#include <string>
#include <vector>

namespace comanip::sim::vf405 {
namespace {

namespace reg_host = drivers::stm32f4::reg_host;

// The heap of a non-PIE process (the tests that give DMA 32-bit addresses) starts at a random
// place above the program (brk randomisation), and now and then covers 0x0800 0000 (seen once in
// about a dozen runs of test_virtual_can on Linux 6.18, x86-64). Then the process runs itself
// again, once, without address randomisation: its heap right after its data.
[[noreturn]] void rerun_without_randomisation() {
  std::ifstream in("/proc/self/cmdline", std::ios::binary);
  const std::string all((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::vector<std::string> args;
  for (std::size_t at = 0; at < all.size();) {
    const std::size_t end = all.find('\0', at);
    args.push_back(all.substr(at, end == std::string::npos ? std::string::npos : end - at));
    if (end == std::string::npos) break;
    at = end + 1;
  }
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  personality(static_cast<unsigned long>(personality(0xFFFFFFFF)) | ADDR_NO_RANDOMIZE);
  execv("/proc/self/exe", argv.data());
  std::fprintf(stderr, "virtual_f405: re-running without address randomisation failed: %s\n", std::strerror(errno));
  std::abort();
}

// Maps `bytes` of zeroed memory at `base` in this process, once: the chip's addresses are free in
// a position-independent Linux process (and below ASan's shadow, under the sanitize preset).
void* map_at(std::uintptr_t base, std::size_t bytes) {
  void* want = reinterpret_cast<void*>(base);
  void* p = mmap(want, bytes, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS | MAP_FIXED_NOREPLACE, -1, 0);
  if (p == MAP_FAILED && errno == EEXIST && (personality(0xFFFFFFFF) & ADDR_NO_RANDOMIZE) == 0) {
    rerun_without_randomisation();
  }
  if (p != want) {
    std::fprintf(stderr, "virtual_f405: cannot map 0x%08lx..+0x%lx at the chip's addresses: %s\n",
                 static_cast<unsigned long>(base), static_cast<unsigned long>(bytes),
                 p == MAP_FAILED ? std::strerror(errno) : "mapped elsewhere");
    std::abort();
  }
  return p;
}

struct Windows {
  std::uint32_t* flash;
  std::uint8_t* peripherals;
};
Windows windows() {
  static const Windows w{static_cast<std::uint32_t*>(map_at(FlashModel::kMemoryBase, FlashModel::kMemoryBytes)),
                         static_cast<std::uint8_t*>(map_at(VirtualF405::kPeripheralBase, VirtualF405::kPeripheralBytes))};
  return w;
}

// Flash wait states for HCLK at 2.7..3.6 V (RM0090 Rev 21 §3.5.1 Table 11, Table 10 in earlier revisions): 0 up to 30 MHz, then one
// per 30 MHz, 5 up to 168 MHz.
std::uint32_t required_wait_states(std::uint32_t hclk_Hz) {
  constexpr std::uint32_t upper_MHz[] = {30, 60, 90, 120, 150, 168};
  for (std::uint32_t ws = 0; ws < 6u; ++ws) {
    if (hclk_Hz <= upper_MHz[ws] * 1'000'000u) return ws;
  }
  return 6u;  // above 168 MHz: no setting is enough (the RCC model reports the overclock)
}

constexpr int gate(int bus, unsigned bit) { return 0x100 * bus + static_cast<int>(bit); }

// DBGMCU (RM0090 §38.16, at 0xE004 2000 on the PPB, outside the peripheral window): IDCODE
// DEV_ID 0x413 (STM32F405/407/415/417, §38.6.1) with REV_ID 0x1007 (revision 1; from memory),
// CR, APB1_FZ and APB2_FZ stored.
constexpr std::uintptr_t kDbgmcuBase = 0xE0042000u;
constexpr std::uint32_t kDbgmcuIdcode = 0x10076413u;

}  // namespace

VirtualF405::VirtualF405(const VirtualF405Config& config)
    : config_(config),
      flash_memory_(windows().flash),
      rcc_(clock_, violations_, config.rcc),
      pwr_(clock_, rcc_),
      flash_(clock_, violations_, flash_memory_, config.flash),
      iwdg_(clock_),
      adc_(*this, violations_),
      dma2_("DMA2", {56, 57, 58, 59, 60, 68, 69, 70}, *this, core_, violations_),
      exti_(core_),
      can1_(clock_, violations_, core_, rcc_),
      blocks_(kPeripheralBytes / kBlockBytes) {
  if (reg_host::attached() != nullptr || board::cortex_m4::host::attached() != nullptr) {
    std::fprintf(stderr, "virtual_f405: another register bus is attached (one virtual MCU at a time)\n");
    std::abort();
  }
  flash_.erase_all_to_ones();  // a new chip
  std::memset(windows().peripherals, 0, kPeripheralBytes);
  iwdg_.set_lsi_Hz(config.lsi_Hz);
  // Base addresses: RM0090 §2.3 Table 1.
  for (unsigned port = 0; port < 9u; ++port) {
    gpio_.push_back(std::make_unique<GpioModel>(port));
    static constexpr const char* kNames[9] = {"GPIOA", "GPIOB", "GPIOC", "GPIOD", "GPIOE",
                                              "GPIOF", "GPIOG", "GPIOH", "GPIOI"};
    map(0x40020000u + 0x400u * port, gpio_.back().get(), kNames[port], gate(0, port));  // AHB1ENR GPIOxEN
  }
  map(0x40023800u, &rcc_, "RCC", -1);
  map(0x40023C00u, &flash_, "FLASH", -1);
  map(0x40007000u, &pwr_, "PWR", gate(1, 28));  // APB1ENR PWREN (§7.3.13)
  map(0x40003000u, &iwdg_, "IWDG", -1);         // LSI domain: no clock gate
  map(0x40000000u, &tim2_, "TIM2", gate(1, 0));  // APB1ENR TIM2EN..TIM5EN 0..3 (§7.3.13)
  map(0x40000400u, &tim3_, "TIM3", gate(1, 1));
  map(0x40000800u, &tim4_, "TIM4", gate(1, 2));
  map(0x40000C00u, &tim5_, "TIM5", gate(1, 3));
  map(0x40010000u, &tim1_, "TIM1", gate(2, 0));  // APB2ENR TIM1EN 0, TIM8EN 1 (§7.3.14)
  map(0x40010400u, &tim8_, "TIM8", gate(2, 1));
  map(0x40011000u, &usart1_, "USART1", gate(2, 4));
  map(BxCanModel::kBase, &can1_, "CAN1", gate(1, BxCanModel::kApb1EnBit));  // APB1ENR CAN1EN
  map(AdcModel::kBase, &adc_, "ADC", gate(2, 8));  // ADC1EN (ADC2EN 9 and ADC3EN 10 not checked)
  map(0x40013800u, &syscfg_, "SYSCFG", gate(2, 14));
  map(0x40013C00u, &exti_, "EXTI", -1);
  map(0x40026400u, &dma2_, "DMA2", gate(0, 22));  // AHB1ENR DMA2EN (§7.3.10)
  rcc_.add_reset_flags(RccModel::kCsrPorRstf | RccModel::kCsrBorRstf | RccModel::kCsrPinRstf, true);
  dbgmcu_[0] = kDbgmcuIdcode;
  previous_bus_ = reg_host::attach(this);
  previous_core_ = board::cortex_m4::host::attach(this);
}

VirtualF405::~VirtualF405() {
  board::cortex_m4::host::attach(previous_core_);
  reg_host::attach(previous_bus_);
}

TimModel& VirtualF405::tim(unsigned n) noexcept {
  switch (n) {
    case 1: return tim1_;
    case 2: return tim2_;
    case 3: return tim3_;
    case 4: return tim4_;
    case 5: return tim5_;
    default: return tim8_;
  }
}

void VirtualF405::sync_core() noexcept {
  // Core clocks at HCLK since the last sync, in chunks of 1 ms (so ps x Hz stays in 64 bits).
  Picoseconds dt = clock_.now() - core_synced_;
  core_synced_ = clock_.now();
  const std::uint64_t hclk = rcc_.hclk_Hz();
  while (dt > 0u) {
    const Picoseconds chunk = dt < 1'000'000'000u ? dt : 1'000'000'000u;
    dt -= chunk;
    core_remainder_ += chunk * hclk;
    core_.advance_cycles(core_remainder_ / kPsPerSecond);
    core_remainder_ %= kPsPerSecond;
  }
}

void VirtualF405::access_time() {
  if (stalling_accesses_ != 0u && ++stalling_accesses_ == 3u) {
    // The stalled handler's second access: the stall first (in core clocks: the SYSCLK of now).
    clock_.advance(cycles_to_ps(stall_cycles_, rcc_.sysclk_Hz()));
    stalling_accesses_ = 0;
  }
  clock_.advance(cycles_to_ps(config_.cycles_per_access, rcc_.sysclk_Hz()));
}

bool VirtualF405::bus_cycle() {
  ++accesses_;
  access_time();
  step();
  return !stopped_;
}

std::uint32_t VirtualF405::core_read(std::uintptr_t address) {
  if (!bus_cycle()) return 0u;
  return CoreModel::claims(address) ? core_.read(address) : 0u;
}

void VirtualF405::core_write(std::uintptr_t address, std::uint32_t value) {
  if (!bus_cycle()) return;
  if (CoreModel::claims(address)) core_.write(address, value);
}

void VirtualF405::core_write_byte(std::uintptr_t address, std::uint8_t value) {
  if (!bus_cycle()) return;
  if (CoreModel::claims(address)) core_.write_byte(address, value);
}

unsigned VirtualF405::run_interrupts() {
  unsigned n = 0;
  for (unsigned e = core_.take(); e != 0u && n < 10'000u; e = core_.take(), ++n) {
    if (Handler h = handlers_[e]; h != nullptr) {
      if (e == stall_exception_ && stall_cycles_ != 0u) {
        stalling_accesses_ = 1u;  // counts from 1: the handler's first access makes it 2
        stall_exception_ = 0;
      }
      h();
      stalling_accesses_ = 0;
    } else {
      unhandled_.push_back(e);
    }
    core_.done();
    can1_.reassert_lines();  // a level line still high pends again at the handler's return
  }
  return n;
}

void VirtualF405::drive_pin(unsigned port, unsigned pin, PinLevel level) {
  GpioModel& g = *gpio_[port % 9u];
  const bool before = g.level(pin) == PinLevel::kHigh;
  g.drive(pin, level);
  const bool after = g.level(pin) == PinLevel::kHigh;
  if (before != after && pin < 16u && syscfg_.port_of_line(pin) == port) exti_.edge(pin, after);
}

void VirtualF405::set_vdd(double volts) {
  if (pwr_.set_vdd(volts)) exti_.edge(16, true);
}

void VirtualF405::pwm_update() {
  if (stopped_) return;
  tim1_.update_event();
  if (tim8_.update_event()) adc_.trigger(14);  // EXTSEL 1110: TIM8 TRGO (RM0090 §13.13.3)
}

bool VirtualF405::adc_dma_request(unsigned adc, std::uintptr_t /*data_address*/) {
  if (!rcc_.ahb1_clocked(22)) return false;
  // DMA2 request mapping (RM0090 §10.3.3 Table 43): stream, channel.
  struct Route {
    unsigned stream, channel;
  };
  static constexpr Route kAdc1[] = {{0, 0}, {4, 0}}, kAdc2[] = {{2, 1}, {3, 1}}, kAdc3[] = {{0, 2}, {1, 2}};
  const Route* routes = adc == 1u ? kAdc1 : adc == 2u ? kAdc2 : kAdc3;
  for (unsigned k = 0; k < 2u; ++k) {
    if (dma2_.request(routes[k].stream, routes[k].channel)) return true;
  }
  return false;
}

std::uint32_t VirtualF405::dma_read(std::uintptr_t address) {
  if (address - kPeripheralBase >= kPeripheralBytes) return 0u;
  const std::uintptr_t offset = address - kPeripheralBase;
  const Block& b = blocks_[offset / kBlockBytes];
  return b.model == nullptr ? 0u : b.model->read(static_cast<std::uint32_t>(offset % kBlockBytes));
}

void VirtualF405::map(std::uintptr_t base, Peripheral* model, const char* name, int g) {
  blocks_[(base - kPeripheralBase) / kBlockBytes] = Block{model, name, g};
}

bool VirtualF405::clocked(const Block& b) noexcept {
  if (b.gate < 0) return true;
  const auto bit = static_cast<unsigned>(b.gate & 0xFF);
  switch (b.gate >> 8) {
    case 0: return rcc_.ahb1_clocked(bit);
    case 1: return rcc_.apb1_clocked(bit);
    default: return rcc_.apb2_clocked(bit);
  }
}

void VirtualF405::advance(Picoseconds dt) {
  // In steps no longer than a millisecond would not change anything: every event is computed
  // at its own instant (the IWDG's expiry, the power cut, a flash operation's end).
  clock_.advance(dt);
  step();
}

void VirtualF405::step() noexcept {
  if (stopped_) return;
  sync_core();
  const Picoseconds now = clock_.now();
  if (cut_at_program_ != 0u && flash_.programs_started() >= cut_at_program_ && flash_.busy()) {
    power_cut_at_ = flash_.operation_midpoint();
    cut_at_program_ = 0;
  }
  if (now >= power_cut_at_ && !power_cut_done_) {
    flash_.cut_power(power_cut_at_);
    power_cut_done_ = true;
    stopped_ = true;
    return;
  }
  rcc_.set_lsi_forced(iwdg_.running());
  if (iwdg_.counting() && now >= iwdg_.expiry()) {
    iwdg_fired_ = true;
    iwdg_fired_at_ = iwdg_.expiry();
    flash_.cut_power(iwdg_fired_at_);  // a reset aborts an erase or a program
    stopped_ = true;
    return;
  }
  flash_.update();
  can1_.update();
}

void VirtualF405::check_clock_rules() noexcept {
  const std::uint32_t hclk = rcc_.hclk_Hz();
  const bool latency_ok = flash_.latency() >= required_wait_states(hclk);
  if (!latency_ok && latency_ok_) {
    violations_.add("FLASH: LATENCY " + std::to_string(flash_.latency()) + " at HCLK " + std::to_string(hclk) +
                    " Hz (RM0090 §3.5.1 Table 11 needs " + std::to_string(required_wait_states(hclk)) + ")");
  }
  latency_ok_ = latency_ok;
  const bool vos_ok = pwr_.scale1() || hclk <= 144'000'000u;  // scale 2: up to 144 MHz (§5.1.3)
  if (!vos_ok && vos_ok_) violations_.add("PWR: HCLK " + std::to_string(hclk) + " Hz with VOS scale 2 (144 MHz at most)");
  vos_ok_ = vos_ok;
}

bool VirtualF405::read(std::uintptr_t address, std::uint32_t& value) {
  if (address - kDbgmcuBase < 0x10u) {
    value = bus_cycle() ? dbgmcu_[(address - kDbgmcuBase) / 4u] : 0u;
    return true;
  }
  const bool in_flash = address - FlashModel::kMemoryBase < FlashModel::kMemoryBytes;
  if (!in_flash && address - kPeripheralBase >= kPeripheralBytes) return false;
  ++accesses_;
  access_time();
  step();
  if (stopped_) {
    value = 0;
    return true;
  }
  if (in_flash) {
    value = flash_.memory_read(static_cast<std::uint32_t>(address - FlashModel::kMemoryBase));
    return true;
  }
  const std::uintptr_t offset = address - kPeripheralBase;
  const Block& b = blocks_[offset / kBlockBytes];
  if (b.model == nullptr) {
    unmodelled_.insert(address);
    return false;  // plain RAM
  }
  if (!clocked(b)) {
    if (reported_.insert(std::string("read ") + b.name).second) {
      violations_.add(std::string(b.name) + ": read while its clock is off (reads 0; RM0090 §7.3.10/13/14)");
    }
    value = 0;
    return true;
  }
  value = b.model->read(static_cast<std::uint32_t>(offset % kBlockBytes));
  if (b.model == &rcc_ || b.model == &flash_ || b.model == &pwr_) check_clock_rules();
  return true;
}

bool VirtualF405::write(std::uintptr_t address, std::uint32_t value) {
  if (address - kDbgmcuBase < 0x10u) {
    const auto word = (address - kDbgmcuBase) / 4u;
    if (bus_cycle() && word != 0u) dbgmcu_[word] = value;  // IDCODE is read-only
    return true;
  }
  const bool in_flash = address - FlashModel::kMemoryBase < FlashModel::kMemoryBytes;
  if (!in_flash && address - kPeripheralBase >= kPeripheralBytes) return false;
  ++accesses_;
  access_time();
  step();
  if (stopped_) return true;  // dropped
  if (in_flash) {
    flash_.memory_write(static_cast<std::uint32_t>(address - FlashModel::kMemoryBase), value);
    return true;
  }
  const std::uintptr_t offset = address - kPeripheralBase;
  const Block& b = blocks_[offset / kBlockBytes];
  if (b.model == nullptr) {
    unmodelled_.insert(address);
    return false;
  }
  if (!clocked(b)) {
    if (reported_.insert(std::string("write ") + b.name).second) {
      violations_.add(std::string(b.name) + ": written while its clock is off (the write is lost; RM0090 §7.3.10/13/14)");
    }
    return true;
  }
  b.model->write(static_cast<std::uint32_t>(offset % kBlockBytes), value);
  // TIM1's TRGO (MMS = enable) is TIM8's ITR0 (RM0090 §17.4.3, Table 94): TIM8 starts with TIM1.
  if (b.model == &tim1_ && tim1_.take_enable_trgo()) tim8_.trigger_input(0);
  if (b.model == &rcc_ || b.model == &flash_ || b.model == &pwr_) check_clock_rules();
  return true;
}

void VirtualF405::reset(ResetCause cause) {
  if (!stopped_) flash_.cut_power(clock_.now());
  rcc_.reset();
  switch (cause) {
    case ResetCause::kPowerOn:
      rcc_.add_reset_flags(RccModel::kCsrPorRstf | RccModel::kCsrBorRstf | RccModel::kCsrPinRstf, true);
      break;
    case ResetCause::kIndependentWatchdog:
      rcc_.add_reset_flags(RccModel::kCsrIwdgRstf | RccModel::kCsrPinRstf, false);
      break;
    case ResetCause::kPin: rcc_.add_reset_flags(RccModel::kCsrPinRstf, false); break;
  }
  pwr_.reset();
  flash_.reset();
  iwdg_.reset();
  for (auto& g : gpio_) g->reset();
  core_.reset();
  for (TimModel* t : {&tim1_, &tim2_, &tim3_, &tim4_, &tim5_, &tim8_}) t->reset();
  adc_.reset();
  dma2_.reset();
  exti_.reset();
  syscfg_.reset();
  usart1_.reset();
  can1_.reset();
  dbgmcu_[1] = dbgmcu_[2] = dbgmcu_[3] = 0;
  core_synced_ = clock_.now();
  core_remainder_ = 0;
  std::memset(windows().peripherals, 0, kPeripheralBytes);
  stopped_ = false;
  iwdg_fired_ = false;
  power_cut_at_ = ~Picoseconds{0};
  power_cut_done_ = false;
  cut_at_program_ = 0;
  latency_ok_ = vos_ok_ = true;
}

}  // namespace comanip::sim::vf405
