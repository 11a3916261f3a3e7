#include "board/qemu_netduinoplus2/emulated_board.hpp"

namespace comanip::board::emulated {
namespace {

constexpr std::uint32_t kTxe = 1u << 7;
constexpr std::uint32_t kUe = 1u << 13;
constexpr std::uint32_t kTe = 1u << 3;
constexpr std::uint32_t kTxeWaitLimit = 100000;  // iterations; a real 115200 character is ~1500
std::uint32_t g_dropped = 0;

void usart1_put(char c) {
  std::uint32_t n = 0;
  while ((read(reg::kUsart1Sr) & kTxe) == 0) {
    if (++n >= kTxeWaitLimit) {
      ++g_dropped;
      return;
    }
  }
  write(reg::kUsart1Dr, static_cast<std::uint8_t>(c));
}

}  // namespace

void usart1_init() noexcept {
  write(reg::kRccApb2Enr, read(reg::kRccApb2Enr) | (1u << 4));
  write(reg::kUsart1Brr, (8u << 4) | 11u);
  write(reg::kUsart1Cr1, kUe | kTe);
}

void usart1_write(const char* s) noexcept {
  for (; *s != '\0'; ++s) usart1_put(*s);
}

std::uint32_t usart1_dropped() noexcept { return g_dropped; }

void systick_start(std::uint32_t reload) noexcept {
  write(reg::kSystRvr, reload & 0x00FFFFFFu);
  write(reg::kSystCvr, 0);
  write(reg::kSystCsr, 0x7u);  // CLKSOURCE = core clock, TICKINT, ENABLE
}

void systick_stop() noexcept { write(reg::kSystCsr, 0); }

void tim2_start() noexcept {
  write(reg::kRccApb1Enr, read(reg::kRccApb1Enr) | 1u);
  write(reg::kTim2Psc, 0);
  write(reg::kTim2Arr, 0xFFFFFFFFu);
  write(reg::kTim2Egr, 1u);  // load PSC and ARR
  write(reg::kTim2Cr1, 1u);  // CEN
}

}  // namespace comanip::board::emulated
