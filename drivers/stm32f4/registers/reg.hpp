#pragma once
// Register access shared by every peripheral header. A peripheral is a struct of `volatile
// std::uint32_t` laid out at the offsets of RM0090; a driver takes a reference to one, so the host
// tests can hand it a zero-initialised block in RAM and the board the real one (memory_map.hpp).
//
// C++20 deprecates compound assignment to a volatile (`reg |= m` warns): every read-modify-write
// goes through these helpers, which also make each bus access visible in the code.
#include <cstdint>

namespace comanip::drivers::stm32f4 {

using Reg = volatile std::uint32_t;

inline void set_bits(Reg& r, std::uint32_t mask) { r = r | mask; }
inline void clear_bits(Reg& r, std::uint32_t mask) { r = r & ~mask; }
// Clears `clear_mask`, then sets `set_mask`, in one write.
inline void modify(Reg& r, std::uint32_t clear_mask, std::uint32_t set_mask) {
  r = (r & ~clear_mask) | set_mask;
}
// `value` placed in a field of `width` bits at `pos` (value masked to the width).
constexpr std::uint32_t field(std::uint32_t value, unsigned pos, unsigned width) {
  const std::uint32_t m = (width >= 32u) ? 0xFFFFFFFFu : ((1u << width) - 1u);
  return (value & m) << pos;
}
constexpr std::uint32_t field_mask(unsigned pos, unsigned width) { return field(0xFFFFFFFFu, pos, width); }
constexpr std::uint32_t bit(unsigned pos) { return 1u << pos; }

}  // namespace comanip::drivers::stm32f4
