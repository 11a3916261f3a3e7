#pragma once
// Counting instructions on the emulated Cortex-M4F, the method of the benchmark images
// (docs/target-benchmarks.md §1). Under `-icount shift=0,sleep=off` QEMU advances virtual time by
// 1 ns an instruction and TIM2 counts at 1 GHz of virtual time, so the difference of two
// TIM2->CNT reads is the number of instructions executed between them; the empty difference,
// measured first, is subtracted. DWT CYCCNT reads 0 in QEMU: these are instructions, not cycles.
#include <cstdint>

#include "board/qemu_netduinoplus2/emulated_board.hpp"

namespace comanip::board::emulated {

// Keeps the compiler from moving work across a timer read.
inline void barrier() { __asm__ volatile("" ::: "memory"); }

// Keeps a value alive and its computation before the next timer read.
template <class T>
inline void keep(const T& value) {
  __asm__ volatile("" : : "r"(&value) : "memory");
}

class InstructionCounter {
 public:
  // Starts TIM2 and measures the empty difference. Returns what ten NOPs measure: 10 if TIM2
  // counts instructions, anything else if the image was not run with -icount shift=0.
  std::uint32_t calibrate() {
    tim2_start();
    overhead_ = 0;
    overhead_ = count([] {});
    return count([] { __asm__ volatile("nop\nnop\nnop\nnop\nnop\nnop\nnop\nnop\nnop\nnop"); });
  }
  std::uint32_t overhead() const { return overhead_; }

  // Instructions executed by f(), the timer's own overhead subtracted.
  template <class F>
  std::uint32_t count(F&& f) const {
    barrier();
    const std::uint32_t t0 = tim2_count();
    barrier();
    f();
    barrier();
    const std::uint32_t t1 = tim2_count();
    barrier();
    return t1 - t0 - overhead_;
  }

 private:
  std::uint32_t overhead_ = 0;
};

// Min, max and mean of a case's counts, and the status bits its steps reported (OR-ed).
struct CountStats {
  const char* name;
  std::uint32_t min = 0xFFFFFFFFu, max = 0;
  std::uint64_t sum = 0;
  std::uint32_t n = 0;
  std::uint32_t status_or = 0;
  void add(std::uint32_t v, std::uint32_t status = 0) {
    min = v < min ? v : min;
    max = v > max ? v : max;
    sum += v;
    ++n;
    status_or |= status;
  }
  std::uint32_t mean() const { return n == 0 ? 0 : static_cast<std::uint32_t>((sum + n / 2) / n); }
};

}  // namespace comanip::board::emulated
