#pragma once
// printf-style formatting into a caller's buffer, without newlib's stdio: newlib-nano's printf
// needs a FILE, hence malloc, and its floating-point conversions allocate too (dtoa), while the
// images here link no heap (linker/stm32f405xg_sections.ld refuses malloc). Used by the emulated
// board's output and by the target test runner (tests/target), whose printf is this.
//
// Conversions: d i u o x X c s p % and f F e E g G, with the flags - + space # 0, a width and a
// precision (digits or *), and the length modifiers hh h l ll j z t (L is accepted; long double is
// double here). Floating-point output carries at most 17 significant digits, which round-trips a
// double, but the last digit may differ from a correctly rounded printf (glibc's): compare numbers
// as numbers, or print their bits in hex.
#include <cstdarg>
#include <cstddef>

namespace comanip::board::text {

// Formats into out[0, cap): always NUL-terminated when cap > 0, truncated if it does not fit.
// Returns the number of characters written (without the NUL).
std::size_t vformat(char* out, std::size_t cap, const char* fmt, std::va_list args) noexcept;
std::size_t format(char* out, std::size_t cap, const char* fmt, ...) noexcept
    __attribute__((format(printf, 3, 4)));

}  // namespace comanip::board::text
