// The emulated joint controller (QEMU 7.2 `-M netduinoplus2`, an STM32F405): the board's startup,
// vector table and fault latch (board/joint_ctrl_f405), the law brought up as on the board, the
// control step run from SysTick on synthetic raw samples (QEMU models no ADC/DMA/encoder timers),
// its outputs printed on USART1 (QEMU's serial0), and the end of the run reported through
// semihosting (SYS_EXIT_EXTENDED: QEMU's exit status).
//
// USART1 output, one line each:
//   comanip qemu_netduinoplus2: <N> control steps ...           banner
//   D <k> <status> <duty0> <duty1> <duty2> <duty3>               every step, hex words
//   T <k> <57 hex words>                                         every tenth step and the last:
//                                                                board/qemu_netduinoplus2/output_record.hpp
//   END steps=<N> hash=<FNV-1a of every step's 57 words> overruns=<n> dropped=<n>
// Exit status: 0 when all N steps ran and were reported, 2 on an overrun (a step's outputs not
// printed before the next step), 3 if the parameter set was refused. A fault latches and waits in
// safe_stop() as on the board (QEMU has no watchdog: the test's timeout ends it).
#include <atomic>
#include <cstddef>
#include <cstdint>

#include "board/stm32f405/control_state.hpp"
#include "board/stm32f405/fault_latch.hpp"
#include "board/qemu_netduinoplus2/emulated_board.hpp"
#include "board/qemu_netduinoplus2/output_record.hpp"
#include "board/qemu_netduinoplus2/semihosting.hpp"
#include "board/qemu_netduinoplus2/synthetic_inputs.hpp"
#include "firmware/law/rcm_law.hpp"

#ifndef COMANIP_QEMU_STEPS
#define COMANIP_QEMU_STEPS 1000
#endif

namespace {

namespace em = comanip::board::emulated;
using comanip::law::RcmLaw;

constexpr std::uint32_t kSteps = COMANIP_QEMU_STEPS;
// 10 kHz from the board's 168 MHz core clock. (QEMU 7.2 runs this reload at 200 µs of virtual
// time: the law counts ticks from the sample, not time, so the rate does not matter here.)
constexpr std::uint32_t kSysTickReload = 168000000u / 10000u - 1u;

// The control state (board/stm32f405/control_state.hpp): SRAM with
// linker/stm32f405xg_state_in_sram.ld (QEMU has no CCM), CCM with the board's script.
COMANIP_CONTROL_STATE RcmLaw g_law;

// The "PWM": the duties of the last step, where the TIM1 compare registers would take them.
volatile float g_pwm_duty[em::kJoints];

// One step's outputs from the interrupt to the main loop.
struct Mailbox {
  std::uint32_t step;
  RcmLaw::Out out;
};
Mailbox g_mailbox;
std::atomic<bool> g_mailbox_full{false};
std::atomic<std::uint32_t> g_steps_run{0};
std::atomic<std::uint32_t> g_overruns{0};

}  // namespace

// The control interrupt of the emulated board: one law step per SysTick.
extern "C" void SysTick_Handler() noexcept {
  const std::uint32_t k = g_steps_run.load(std::memory_order_relaxed) + 1;
  if (k > kSteps) return;
  g_steps_run.store(k, std::memory_order_relaxed);
  const RcmLaw::Out out = g_law.step(em::synthetic_sample(k));
  for (std::size_t j = 0; j < static_cast<std::size_t>(em::kJoints); ++j) g_pwm_duty[j] = out.duty[j];
  if (g_mailbox_full.load(std::memory_order_acquire)) {
    g_overruns.fetch_add(1, std::memory_order_relaxed);
    return;
  }
  g_mailbox.step = k;
  g_mailbox.out = out;
  g_mailbox_full.store(true, std::memory_order_release);
}

namespace {

void print(const char* s) { em::usart1_write(s); }

// A line of text from strings, hex words and decimals: no printf, so that the image carries no
// floating-point formatting (board/qemu_netduinoplus2/text_format.cpp is for the test images).
class Line {
 public:
  Line& str(const char* s) {
    while (*s != '\0') put(*s++);
    return *this;
  }
  Line& hex(std::uint32_t v) {
    for (int shift = 28; shift >= 0; shift -= 4) put("0123456789abcdef"[(v >> shift) & 0xFu]);
    return *this;
  }
  Line& dec(std::uint32_t v) {
    char digits[10];
    int n = 0;
    do {
      digits[n++] = static_cast<char>('0' + v % 10u);
      v /= 10u;
    } while (v != 0);
    while (n > 0) put(digits[--n]);
    return *this;
  }
  void send() {
    buf_[len_] = '\0';
    print(buf_);
    len_ = 0;
  }

 private:
  void put(char c) {
    if (len_ + 1 < sizeof buf_) buf_[len_++] = c;
  }
  char buf_[16 + 9 * em::kRecordWords];
  std::size_t len_ = 0;
};

void print_record(std::uint32_t k, const em::Record& r, bool full) {
  Line line;
  line.str("D ").dec(k).str(" ").hex(r[5]);
  for (std::size_t j = 0; j < 4; ++j) line.str(" ").hex(r[j]);
  line.str("\n").send();
  if (!full) return;
  line.str("T ").dec(k);
  for (const std::uint32_t w : r) line.str(" ").hex(w);
  line.str("\n").send();
}

[[noreturn]] void finish(int status, std::uint32_t reported, std::uint32_t hash) {
  em::systick_stop();
  Line()
      .str("END steps=")
      .dec(reported)
      .str(" hash=")
      .hex(hash)
      .str(" overruns=")
      .dec(g_overruns.load())
      .str(" dropped=")
      .dec(em::usart1_dropped())
      .str("\n")
      .send();
  comanip::board::semihosting::exit(status);
}

}  // namespace

int main() {
  em::usart1_init();
  Line().str("comanip qemu_netduinoplus2: ").dec(kSteps).str(" control steps from SysTick, synthetic inputs\n").send();
  comanip::board::FaultRecord boot_fault{};
  if (comanip::board::latched_fault(boot_fault)) {
    Line().str("latched fault at boot: code ").dec(boot_fault.code).str("\n").send();
  }

  // Bring-up as on the board: stage, validate and commit the reference set; reference the
  // encoders on the sample of step 0.
  if (const comanip::law::ParamError e = g_law.stage(comanip::law::reference_rcm_params());
      e || !g_law.commit()) {
    char name[64];
    comanip::law::format_error_name(e, name);
    Line().str("parameter set refused: ").str(name).str("\n").send();
    finish(3, 0, 0);
  }
  const auto& q0 = em::kReferencePose;
  g_law.reset(em::synthetic_sample(0), RcmLaw::JointVector(q0[0], q0[1], q0[2], q0[3]));

  em::systick_start(kSysTickReload);
  std::uint32_t hash = em::kFnvOffset;
  std::uint32_t reported = 0;
  while (reported < kSteps) {
    if (!g_mailbox_full.load(std::memory_order_acquire)) {
      __asm__ volatile("wfi");
      continue;
    }
    const std::uint32_t k = g_mailbox.step;
    const em::Record r = em::record_words(g_mailbox.out);
    g_mailbox_full.store(false, std::memory_order_release);
    if (k != reported + 1) break;  // a step's outputs were lost
    reported = k;
    hash = em::fnv1a(hash, r);
    print_record(k, r, k % em::kFullRecordEvery == 0 || k == kSteps);
  }
  const bool complete = reported == kSteps && g_overruns.load() == 0 && em::usart1_dropped() == 0;
  finish(complete ? 0 : 2, reported, hash);
}
