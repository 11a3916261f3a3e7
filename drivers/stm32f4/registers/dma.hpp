#pragma once
// DMA1/DMA2 (RM0090 §10.5 "DMA registers", map §10.5.11). Stream x's six registers start at
// 0x10 + 0x18 * x (checked against the CMSIS DMAx_Streamy_BASE values); SxCR fields against the
// SVD-derived table (EN 0, DMEIE 1, TEIE 2, HTIE 3, TCIE 4, PFCTRL 5, DIR 6/2, CIRC 8, PINC 9,
// MINC 10, PSIZE 11/2, MSIZE 13/2, PINCOS 15, PL 16/2, DBM 18, CT 19, PBURST 21/2, MBURST 23/2,
// CHSEL 25/3).
#include <cstddef>

#include "drivers/stm32f4/registers/reg.hpp"

namespace comanip::drivers::stm32f4 {

struct DmaStreamRegs {
  Reg CR;    // +0x00 §10.5.5
  Reg NDTR;  // +0x04
  Reg PAR;   // +0x08
  Reg M0AR;  // +0x0C
  Reg M1AR;  // +0x10
  Reg FCR;   // +0x14
};
static_assert(sizeof(DmaStreamRegs) == 0x18);

struct DmaRegs {
  Reg LISR;   // 0x00 streams 0..3
  Reg HISR;   // 0x04 streams 4..7
  Reg LIFCR;  // 0x08
  Reg HIFCR;  // 0x0C
  DmaStreamRegs S[8];
};
static_assert(offsetof(DmaRegs, LIFCR) == 0x08);
static_assert(offsetof(DmaRegs, S) == 0x10);
static_assert(offsetof(DmaRegs, S[1]) == 0x28);
static_assert(offsetof(DmaRegs, S[7]) == 0xB8);

namespace dma {
inline constexpr std::uint32_t kCrEn = bit(0);
inline constexpr std::uint32_t kCrTeie = bit(2);
inline constexpr std::uint32_t kCrTcie = bit(4);
inline constexpr unsigned kDirPos = 6, kDirWidth = 2;  // 00 peripheral-to-memory
inline constexpr std::uint32_t kCrCirc = bit(8);
inline constexpr std::uint32_t kCrMinc = bit(10);
inline constexpr unsigned kPsizePos = 11, kMsizePos = 13, kSizeWidth = 2;  // 01 16 bit, 10 32 bit
inline constexpr std::uint32_t kSize16 = 1u, kSize32 = 2u;
inline constexpr unsigned kPlPos = 16, kPlWidth = 2;  // 11 very high
inline constexpr unsigned kChselPos = 25, kChselWidth = 3;
// Flags of stream x in LISR/HISR (x%4 = 0..3 at bit offsets 0, 6, 16, 22): FEIF +0, DMEIF +2,
// TEIF +3, HTIF +4, TCIF +5. The same positions in LIFCR/HIFCR clear them.
constexpr unsigned flag_shift(unsigned stream) {
  constexpr unsigned shifts[4] = {0u, 6u, 16u, 22u};
  return shifts[stream % 4u];
}
inline constexpr std::uint32_t kAllFlags = bit(0) | bit(2) | bit(3) | bit(4) | bit(5);
inline constexpr std::uint32_t kTcif = bit(5);
inline constexpr std::uint32_t kTeif = bit(3);
}  // namespace dma

}  // namespace comanip::drivers::stm32f4
