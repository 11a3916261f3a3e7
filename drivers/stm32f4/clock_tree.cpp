#include "drivers/stm32f4/clock_tree.hpp"

namespace comanip::drivers::stm32f4 {

DriverError configure_clock_tree(RccRegs& rcc, FlashRegs& flash, PwrRegs& pwr, const ClockConfig& c) {
  if (!pll_config_valid(c)) return DriverError::kInvalidConfig;

  // Scale 1 is the reset value of VOS on the F405, written anyway: 168 MHz needs it.
  set_bits(rcc.APB1ENR, rcc::kApb1PwrEn);
  set_bits(pwr.CR, pwr::kCrVosScale1);

  set_bits(rcc.CR, rcc::kCrHseOn);
  if (!wait_until([&] { return (rcc.CR & rcc::kCrHseRdy) != 0u; }, kHseReadyPolls)) {
    return DriverError::kHseTimeout;
  }

  const std::uint32_t ws = flash_wait_states(hclk_Hz(c));
  flash.ACR = field(ws, flash::kLatencyPos, flash::kLatencyWidth) | flash::kAcrPrftEn | flash::kAcrIcEn |
              flash::kAcrDcEn;
  // RM0090 §3.5.1: check the new latency is taken before raising the clock.
  if ((flash.ACR & field_mask(flash::kLatencyPos, flash::kLatencyWidth)) !=
      field(ws, flash::kLatencyPos, flash::kLatencyWidth)) {
    return DriverError::kFlashLatencyNotSet;
  }

  modify(rcc.CFGR,
         field_mask(rcc::kHprePos, rcc::kHpreWidth) | field_mask(rcc::kPpre1Pos, rcc::kPpre1Width) |
             field_mask(rcc::kPpre2Pos, rcc::kPpre2Width),
         field(apb_prescaler_code(c.apb1_divider), rcc::kPpre1Pos, rcc::kPpre1Width) |
             field(apb_prescaler_code(c.apb2_divider), rcc::kPpre2Pos, rcc::kPpre2Width));

  // PLLCFGR may only be written with the PLL off (it is, from reset); written whole.
  rcc.PLLCFGR = pllcfgr_value(c.pll);
  set_bits(rcc.CR, rcc::kCrPllOn);
  if (!wait_until([&] { return (rcc.CR & rcc::kCrPllRdy) != 0u; }, kPllReadyPolls)) {
    return DriverError::kPllTimeout;
  }
  if (!wait_until([&] { return (pwr.CSR & pwr::kCsrVosRdy) != 0u; }, kVosReadyPolls)) {
    return DriverError::kVoltageScaleTimeout;
  }

  modify(rcc.CFGR, field_mask(rcc::kSwPos, rcc::kSwWidth), field(rcc::kSwPll, rcc::kSwPos, rcc::kSwWidth));
  if (!wait_until([&] { return (rcc.CFGR & field_mask(rcc::kSwsPos, rcc::kSwsWidth)) ==
                               field(rcc::kSwPll, rcc::kSwsPos, rcc::kSwsWidth); },
                  kClockSwitchPolls)) {
    return DriverError::kClockSwitchTimeout;
  }
  return DriverError::kOk;
}

}  // namespace comanip::drivers::stm32f4
