#include "drivers/stm32f4/flash_storage.hpp"

namespace comanip::drivers::stm32f4 {
namespace {

bool wait_not_busy(FlashRegs& f, std::uint32_t polls) {
  return wait_until([&] { return (f.SR & flash::kSrBsy) == 0u; }, polls);
}

// Flags left by an earlier operation would be taken for this one's: cleared by writing 1 to the
// ones set (rc_w1), and only those.
void clear_stale_flags(FlashRegs& f) {
  const std::uint32_t stale = f.SR & (flash::kSrErrors | flash::kSrEop);
  if (stale != 0u) f.SR = stale;
}

}  // namespace

void flash_reset_caches(FlashRegs& f) {
  const std::uint32_t enabled = f.ACR & (flash::kAcrIcEn | flash::kAcrDcEn);
  clear_bits(f.ACR, flash::kAcrIcEn | flash::kAcrDcEn);
  set_bits(f.ACR, flash::kAcrIcRst | flash::kAcrDcRst);
  clear_bits(f.ACR, flash::kAcrIcRst | flash::kAcrDcRst);
  set_bits(f.ACR, enabled);
}

DriverError flash_unlock(FlashRegs& f) {
  if ((f.CR & flash::kCrLock) == 0u) return DriverError::kOk;
  f.KEYR = flash::kKey1;
  f.KEYR = flash::kKey2;
  return (f.CR & flash::kCrLock) == 0u ? DriverError::kOk : DriverError::kFlashUnlockFailed;
}

DriverError flash_erase_parameter_sector(FlashRegs& f, std::uint32_t sector, std::uint32_t polls) {
  if (sector != 10u && sector != 11u) return DriverError::kFlashSectorRefused;
  if (!wait_not_busy(f, polls)) return DriverError::kFlashBusyTimeout;
  const DriverError u = flash_unlock(f);
  if (u != DriverError::kOk) return u;
  clear_stale_flags(f);
  f.CR = field(flash::kPsizeX32, flash::kPsizePos, flash::kPsizeWidth) | flash::kCrSer |
         field(sector, flash::kSnbPos, flash::kSnbWidth);
  set_bits(f.CR, flash::kCrStrt);
  const bool done = wait_not_busy(f, polls);
  const DriverError e = done ? flash_error_from_status(f.SR) : DriverError::kFlashBusyTimeout;
  clear_bits(f.CR, flash::kCrSer | field_mask(flash::kSnbPos, flash::kSnbWidth));
  flash_lock(f);
  return e;
}

DriverError flash_program_words(FlashRegs& f, const FlashWindow& w, std::uint32_t address, const std::uint32_t* words,
                                std::size_t count, std::uint32_t polls) {
  const std::uint64_t end = static_cast<std::uint64_t>(address) + 4ull * count;
  if ((address & 3u) != 0u || address < memory_map::kFlashSector10 || end > memory_map::kFlashEnd ||
      w.sector10_words == nullptr) {
    return DriverError::kFlashAddressRefused;
  }
  if (!wait_not_busy(f, polls)) return DriverError::kFlashBusyTimeout;
  const DriverError u = flash_unlock(f);
  if (u != DriverError::kOk) return u;
  clear_stale_flags(f);
  f.CR = field(flash::kPsizeX32, flash::kPsizePos, flash::kPsizeWidth) | flash::kCrPg;
  DriverError e = DriverError::kOk;
  const std::size_t first = (address - memory_map::kFlashSector10) / 4u;
  for (std::size_t i = 0; i < count; ++i) {
    w.sector10_words[first + i] = words[i];
    if (!wait_not_busy(f, polls)) { e = DriverError::kFlashBusyTimeout; break; }
    e = flash_error_from_status(f.SR);
    if (e != DriverError::kOk) break;
  }
  clear_bits(f.CR, flash::kCrPg);
  flash_lock(f);
  return e;
}

}  // namespace comanip::drivers::stm32f4
