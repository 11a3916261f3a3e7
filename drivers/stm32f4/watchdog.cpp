#include "drivers/stm32f4/watchdog.hpp"

namespace comanip::drivers::stm32f4 {

DriverError iwdg_start(IwdgRegs& w, std::uint32_t timeout_ms, std::uint32_t lsi_Hz) {
  const IwdgSetting s = iwdg_setting_for(timeout_ms, lsi_Hz);
  if (!s.ok) return DriverError::kIwdgTimeoutOutOfRange;
  w.KR = iwdg::kKeyStart;   // starts the LSI and the counter
  w.KR = iwdg::kKeyUnlock;  // PR and RLR writable
  w.PR = s.pr;
  w.RLR = s.rlr;
  if (!wait_until([&] { return (w.SR & (iwdg::kSrPvu | iwdg::kSrRvu)) == 0u; }, kIwdgUpdatePolls)) {
    return DriverError::kIwdgUpdateTimeout;
  }
  w.KR = iwdg::kKeyReload;  // load the new reload value now; also relocks PR/RLR
  return DriverError::kOk;
}

}  // namespace comanip::drivers::stm32f4
