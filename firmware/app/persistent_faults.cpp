#include "firmware/app/persistent_faults.hpp"

#include <initializer_list>

namespace comanip::app {
namespace {

constexpr std::uint32_t kMagic = 0xC0FA17EDu;

std::uint32_t seal(const FaultSnapshot& s) {
  // A rotate-xor-multiply fold (each word changes every bit of the result).
  std::uint32_t h = 0x9E3779B9u;
  for (const std::uint32_t w : {kMagic, s.latched, s.first, s.i2t_motors, s.board_code}) {
    h = ((h << 7) | (h >> 25)) ^ w;
    h *= 0x85EBCA6Bu;
  }
  return h;
}

}  // namespace

bool load_faults(const volatile PersistentFaults& r, FaultSnapshot& out) noexcept {
  const FaultSnapshot s{r.latched, r.first, r.i2t_motors, r.board_code};
  if (r.magic != kMagic || r.check != seal(s) || s.latched == 0u) return false;
  out = s;
  return true;
}

void store_faults(volatile PersistentFaults& r, const FaultSnapshot& s) noexcept {
  if (s.latched == 0u) {
    r.magic = 0u;
    r.check = 0u;
    r.latched = 0u;
    return;
  }
  r.magic = 0u;  // invalid while half written
  r.latched = s.latched;
  r.first = s.first;
  r.i2t_motors = s.i2t_motors;
  r.board_code = s.board_code;
  r.check = seal(s);
  r.magic = kMagic;
}

}  // namespace comanip::app
