// Reset and exception entry for the STM32F405 (Cortex-M4F): the vector table, the reset handler
// and the fault path. The memory layout it relies on is linker/stm32f405xg_sections.ld.
//
// Reset, in this order:
//   1. MSP := _estack (the core loaded it from the table already; a bootloader may not have)
//   2. FPU on: CPACR CP10/CP11 full access, DSB, ISB, all in assembly. The application is built
//      with -mfloat-abi=hard, so the compiler may use FP registers anywhere in C++ (even to copy
//      memory); no C++ runs before this.
//   3. comanip_startup(): VTOR, fault classes, .data and .control_state copied from flash,
//      .control_state_bss and .bss zeroed (.noinit untouched), the MPU guard below the stack,
//      static constructors. The stack and the control state are in CCM on the board (SRAM in
//      the image booted under QEMU); CCM is clocked from reset (RCC_AHB1ENR.CCMDATARAMEN = 1).
//   4. main(), which does not return; if it did, the fault path latches kMainReturned.
#include <array>
#include <cstddef>
#include <cstdint>
#include <cstring>

#include "board/stm32f405/cortex_m4.hpp"
#include "board/stm32f405/fault_latch.hpp"
#include "drivers/stm32f4/registers/memory_map.hpp"
#include "drivers/stm32f4/registers/rcc.hpp"

// Linker script symbols (linker/stm32f405xg_sections.ld): only their addresses mean anything.
extern "C" {
extern std::uint32_t _estack[];
extern std::uint32_t _sstack[];
extern std::uint32_t _stack_guard_start[];
extern std::uint32_t _stack_guard_end[];
extern std::uint32_t _sidata[];
extern std::uint32_t _sdata[];
extern std::uint32_t _edata[];
extern std::uint32_t _sicontrol_state[];
extern std::uint32_t _scontrol_state[];
extern std::uint32_t _econtrol_state[];
extern std::uint32_t _scontrol_state_bss[];
extern std::uint32_t _econtrol_state_bss[];
extern std::uint32_t _sbss[];
extern std::uint32_t _ebss[];
extern void (*__preinit_array_start[])();
extern void (*__preinit_array_end[])();
extern void (*__init_array_start[])();
extern void (*__init_array_end[])();
}

// ---------------------------------------------------------------------------------------------
// Handlers. Every exception and interrupt without a handler of its own enters the fault path
// through Default_Handler. The names of the device interrupts are weak: a driver that defines,
// say, DMA2_Stream0_IRQHandler takes its slot. The four fault exceptions are the board's own.

extern "C" {
void Reset_Handler() noexcept;
void Default_Handler() noexcept;
void HardFault_Handler() noexcept __attribute__((alias("Default_Handler")));
void MemManage_Handler() noexcept __attribute__((alias("Default_Handler")));
void BusFault_Handler() noexcept __attribute__((alias("Default_Handler")));
void UsageFault_Handler() noexcept __attribute__((alias("Default_Handler")));
}

#define COMANIP_WEAK_HANDLER(name) \
  extern "C" void name() noexcept __attribute__((weak, alias("Default_Handler")))

COMANIP_WEAK_HANDLER(NMI_Handler);
COMANIP_WEAK_HANDLER(SVC_Handler);
COMANIP_WEAK_HANDLER(DebugMon_Handler);
COMANIP_WEAK_HANDLER(PendSV_Handler);
COMANIP_WEAK_HANDLER(SysTick_Handler);

COMANIP_WEAK_HANDLER(WWDG_IRQHandler);
COMANIP_WEAK_HANDLER(PVD_IRQHandler);
COMANIP_WEAK_HANDLER(TAMP_STAMP_IRQHandler);
COMANIP_WEAK_HANDLER(RTC_WKUP_IRQHandler);
COMANIP_WEAK_HANDLER(FLASH_IRQHandler);
COMANIP_WEAK_HANDLER(RCC_IRQHandler);
COMANIP_WEAK_HANDLER(EXTI0_IRQHandler);
COMANIP_WEAK_HANDLER(EXTI1_IRQHandler);
COMANIP_WEAK_HANDLER(EXTI2_IRQHandler);
COMANIP_WEAK_HANDLER(EXTI3_IRQHandler);
COMANIP_WEAK_HANDLER(EXTI4_IRQHandler);
COMANIP_WEAK_HANDLER(DMA1_Stream0_IRQHandler);
COMANIP_WEAK_HANDLER(DMA1_Stream1_IRQHandler);
COMANIP_WEAK_HANDLER(DMA1_Stream2_IRQHandler);
COMANIP_WEAK_HANDLER(DMA1_Stream3_IRQHandler);
COMANIP_WEAK_HANDLER(DMA1_Stream4_IRQHandler);
COMANIP_WEAK_HANDLER(DMA1_Stream5_IRQHandler);
COMANIP_WEAK_HANDLER(DMA1_Stream6_IRQHandler);
COMANIP_WEAK_HANDLER(ADC_IRQHandler);
COMANIP_WEAK_HANDLER(CAN1_TX_IRQHandler);
COMANIP_WEAK_HANDLER(CAN1_RX0_IRQHandler);
COMANIP_WEAK_HANDLER(CAN1_RX1_IRQHandler);
COMANIP_WEAK_HANDLER(CAN1_SCE_IRQHandler);
COMANIP_WEAK_HANDLER(EXTI9_5_IRQHandler);
COMANIP_WEAK_HANDLER(TIM1_BRK_TIM9_IRQHandler);
COMANIP_WEAK_HANDLER(TIM1_UP_TIM10_IRQHandler);
COMANIP_WEAK_HANDLER(TIM1_TRG_COM_TIM11_IRQHandler);
COMANIP_WEAK_HANDLER(TIM1_CC_IRQHandler);
COMANIP_WEAK_HANDLER(TIM2_IRQHandler);
COMANIP_WEAK_HANDLER(TIM3_IRQHandler);
COMANIP_WEAK_HANDLER(TIM4_IRQHandler);
COMANIP_WEAK_HANDLER(I2C1_EV_IRQHandler);
COMANIP_WEAK_HANDLER(I2C1_ER_IRQHandler);
COMANIP_WEAK_HANDLER(I2C2_EV_IRQHandler);
COMANIP_WEAK_HANDLER(I2C2_ER_IRQHandler);
COMANIP_WEAK_HANDLER(SPI1_IRQHandler);
COMANIP_WEAK_HANDLER(SPI2_IRQHandler);
COMANIP_WEAK_HANDLER(USART1_IRQHandler);
COMANIP_WEAK_HANDLER(USART2_IRQHandler);
COMANIP_WEAK_HANDLER(USART3_IRQHandler);
COMANIP_WEAK_HANDLER(EXTI15_10_IRQHandler);
COMANIP_WEAK_HANDLER(RTC_Alarm_IRQHandler);
COMANIP_WEAK_HANDLER(OTG_FS_WKUP_IRQHandler);
COMANIP_WEAK_HANDLER(TIM8_BRK_TIM12_IRQHandler);
COMANIP_WEAK_HANDLER(TIM8_UP_TIM13_IRQHandler);
COMANIP_WEAK_HANDLER(TIM8_TRG_COM_TIM14_IRQHandler);
COMANIP_WEAK_HANDLER(TIM8_CC_IRQHandler);
COMANIP_WEAK_HANDLER(DMA1_Stream7_IRQHandler);
COMANIP_WEAK_HANDLER(FSMC_IRQHandler);
COMANIP_WEAK_HANDLER(SDIO_IRQHandler);
COMANIP_WEAK_HANDLER(TIM5_IRQHandler);
COMANIP_WEAK_HANDLER(SPI3_IRQHandler);
COMANIP_WEAK_HANDLER(UART4_IRQHandler);
COMANIP_WEAK_HANDLER(UART5_IRQHandler);
COMANIP_WEAK_HANDLER(TIM6_DAC_IRQHandler);
COMANIP_WEAK_HANDLER(TIM7_IRQHandler);
COMANIP_WEAK_HANDLER(DMA2_Stream0_IRQHandler);
COMANIP_WEAK_HANDLER(DMA2_Stream1_IRQHandler);
COMANIP_WEAK_HANDLER(DMA2_Stream2_IRQHandler);
COMANIP_WEAK_HANDLER(DMA2_Stream3_IRQHandler);
COMANIP_WEAK_HANDLER(DMA2_Stream4_IRQHandler);
COMANIP_WEAK_HANDLER(CAN2_TX_IRQHandler);
COMANIP_WEAK_HANDLER(CAN2_RX0_IRQHandler);
COMANIP_WEAK_HANDLER(CAN2_RX1_IRQHandler);
COMANIP_WEAK_HANDLER(CAN2_SCE_IRQHandler);
COMANIP_WEAK_HANDLER(OTG_FS_IRQHandler);
COMANIP_WEAK_HANDLER(DMA2_Stream5_IRQHandler);
COMANIP_WEAK_HANDLER(DMA2_Stream6_IRQHandler);
COMANIP_WEAK_HANDLER(DMA2_Stream7_IRQHandler);
COMANIP_WEAK_HANDLER(USART6_IRQHandler);
COMANIP_WEAK_HANDLER(I2C3_EV_IRQHandler);
COMANIP_WEAK_HANDLER(I2C3_ER_IRQHandler);
COMANIP_WEAK_HANDLER(OTG_HS_EP1_OUT_IRQHandler);
COMANIP_WEAK_HANDLER(OTG_HS_EP1_IN_IRQHandler);
COMANIP_WEAK_HANDLER(OTG_HS_WKUP_IRQHandler);
COMANIP_WEAK_HANDLER(OTG_HS_IRQHandler);
COMANIP_WEAK_HANDLER(HASH_RNG_IRQHandler);
COMANIP_WEAK_HANDLER(FPU_IRQHandler);

#undef COMANIP_WEAK_HANDLER

// ---------------------------------------------------------------------------------------------
// The vector table (RM0090 §12.2, table 61): initial SP, 15 core exceptions, 82 device
// interrupts. The STM32F405 lacks the F407's Ethernet (IRQ 61, 62) and camera interface (78) and
// the F415's crypto processor (79); those slots go to Default_Handler like every unused one. The
// core's reserved slots hold 0, as the architecture has them.

namespace {

using Handler = void (*)() noexcept;

struct VectorTable {
  const void* initial_sp;
  Handler reset;
  std::array<Handler, 14> core;  // exceptions 2..15
  std::array<Handler, 82> irq;   // device interrupts 0..81 (exceptions 16..97)
};
static_assert(sizeof(VectorTable) == (16 + 82) * sizeof(std::uint32_t));

}  // namespace

extern "C" const VectorTable g_vector_table;

[[gnu::used, gnu::section(".isr_vector")]] constinit const VectorTable g_vector_table = {
    _estack,
    Reset_Handler,
    {
        NMI_Handler,         // 2
        HardFault_Handler,   // 3
        MemManage_Handler,   // 4
        BusFault_Handler,    // 5
        UsageFault_Handler,  // 6
        nullptr,             // 7  reserved
        nullptr,             // 8  reserved
        nullptr,             // 9  reserved
        nullptr,             // 10 reserved
        SVC_Handler,         // 11
        DebugMon_Handler,    // 12
        nullptr,             // 13 reserved
        PendSV_Handler,      // 14
        SysTick_Handler,     // 15
    },
    {
        WWDG_IRQHandler,                // 0
        PVD_IRQHandler,                 // 1
        TAMP_STAMP_IRQHandler,          // 2
        RTC_WKUP_IRQHandler,            // 3
        FLASH_IRQHandler,               // 4
        RCC_IRQHandler,                 // 5
        EXTI0_IRQHandler,               // 6
        EXTI1_IRQHandler,               // 7
        EXTI2_IRQHandler,               // 8
        EXTI3_IRQHandler,               // 9
        EXTI4_IRQHandler,               // 10
        DMA1_Stream0_IRQHandler,        // 11
        DMA1_Stream1_IRQHandler,        // 12
        DMA1_Stream2_IRQHandler,        // 13
        DMA1_Stream3_IRQHandler,        // 14
        DMA1_Stream4_IRQHandler,        // 15
        DMA1_Stream5_IRQHandler,        // 16
        DMA1_Stream6_IRQHandler,        // 17
        ADC_IRQHandler,                 // 18 ADC1, ADC2, ADC3
        CAN1_TX_IRQHandler,             // 19
        CAN1_RX0_IRQHandler,            // 20
        CAN1_RX1_IRQHandler,            // 21
        CAN1_SCE_IRQHandler,            // 22
        EXTI9_5_IRQHandler,             // 23
        TIM1_BRK_TIM9_IRQHandler,       // 24
        TIM1_UP_TIM10_IRQHandler,       // 25
        TIM1_TRG_COM_TIM11_IRQHandler,  // 26
        TIM1_CC_IRQHandler,             // 27
        TIM2_IRQHandler,                // 28
        TIM3_IRQHandler,                // 29
        TIM4_IRQHandler,                // 30
        I2C1_EV_IRQHandler,             // 31
        I2C1_ER_IRQHandler,             // 32
        I2C2_EV_IRQHandler,             // 33
        I2C2_ER_IRQHandler,             // 34
        SPI1_IRQHandler,                // 35
        SPI2_IRQHandler,                // 36
        USART1_IRQHandler,              // 37
        USART2_IRQHandler,              // 38
        USART3_IRQHandler,              // 39
        EXTI15_10_IRQHandler,           // 40
        RTC_Alarm_IRQHandler,           // 41
        OTG_FS_WKUP_IRQHandler,         // 42
        TIM8_BRK_TIM12_IRQHandler,      // 43
        TIM8_UP_TIM13_IRQHandler,       // 44
        TIM8_TRG_COM_TIM14_IRQHandler,  // 45
        TIM8_CC_IRQHandler,             // 46
        DMA1_Stream7_IRQHandler,        // 47
        FSMC_IRQHandler,                // 48
        SDIO_IRQHandler,                // 49
        TIM5_IRQHandler,                // 50
        SPI3_IRQHandler,                // 51
        UART4_IRQHandler,               // 52
        UART5_IRQHandler,               // 53
        TIM6_DAC_IRQHandler,            // 54
        TIM7_IRQHandler,                // 55
        DMA2_Stream0_IRQHandler,        // 56
        DMA2_Stream1_IRQHandler,        // 57
        DMA2_Stream2_IRQHandler,        // 58
        DMA2_Stream3_IRQHandler,        // 59
        DMA2_Stream4_IRQHandler,        // 60
        Default_Handler,                // 61 (Ethernet on the F407)
        Default_Handler,                // 62 (Ethernet wakeup on the F407)
        CAN2_TX_IRQHandler,             // 63
        CAN2_RX0_IRQHandler,            // 64
        CAN2_RX1_IRQHandler,            // 65
        CAN2_SCE_IRQHandler,            // 66
        OTG_FS_IRQHandler,              // 67
        DMA2_Stream5_IRQHandler,        // 68
        DMA2_Stream6_IRQHandler,        // 69
        DMA2_Stream7_IRQHandler,        // 70
        USART6_IRQHandler,              // 71
        I2C3_EV_IRQHandler,             // 72
        I2C3_ER_IRQHandler,             // 73
        OTG_HS_EP1_OUT_IRQHandler,      // 74
        OTG_HS_EP1_IN_IRQHandler,       // 75
        OTG_HS_WKUP_IRQHandler,         // 76
        OTG_HS_IRQHandler,              // 77
        Default_Handler,                // 78 (camera interface on the F407)
        Default_Handler,                // 79 (crypto processor on the F415)
        HASH_RNG_IRQHandler,            // 80 RNG (and HASH on the F415)
        FPU_IRQHandler,                 // 81
    },
};

// ---------------------------------------------------------------------------------------------
// Reset.

namespace {

std::size_t bytes_between(const void* begin, const void* end) {
  return reinterpret_cast<std::uintptr_t>(end) - reinterpret_cast<std::uintptr_t>(begin);
}

// The guard below the main stack becomes an MPU region nobody may touch: an overflow then ends
// in MemManage, with the fault latched, instead of silently overwriting .bss.
void protect_stack_guard() {
  namespace m4 = comanip::board::cortex_m4;
  const auto base = reinterpret_cast<std::uintptr_t>(_stack_guard_start);
  const auto size = static_cast<std::uint32_t>(bytes_between(_stack_guard_start, _stack_guard_end));
  const auto log2_size = static_cast<std::uint32_t>(__builtin_ctz(size));
  m4::write(m4::kMpuRnr, 0);
  m4::write(m4::kMpuRbar, static_cast<std::uint32_t>(base));
  m4::write(m4::kMpuRasr, m4::kRasrXn | m4::kRasrApNoAccess | m4::kRasrNormalSram |
                              m4::rasr_size(log2_size) | m4::kRasrEnable);
  m4::write(m4::kMpuCtrl, m4::kMpuCtrlPrivDefEna | m4::kMpuCtrlEnable);
  m4::data_sync_barrier();
  m4::instruction_sync_barrier();
}

void run_constructors() {
  const std::size_t n_pre = bytes_between(__preinit_array_start, __preinit_array_end) / sizeof(void (*)());
  for (std::size_t i = 0; i < n_pre; ++i) __preinit_array_start[i]();
  const std::size_t n_init = bytes_between(__init_array_start, __init_array_end) / sizeof(void (*)());
  for (std::size_t i = 0; i < n_init; ++i) __init_array_start[i]();
}

}  // namespace

// Step 3 of the reset sequence (see the top of the file), called from Reset_Handler.
extern "C" [[gnu::used]] void comanip_startup() noexcept {
  namespace m4 = comanip::board::cortex_m4;
  m4::write(m4::kVtor, static_cast<std::uint32_t>(reinterpret_cast<std::uintptr_t>(&g_vector_table)));
  m4::write(m4::kShcsr, m4::read(m4::kShcsr) | m4::kShcsrMemFaultEna | m4::kShcsrBusFaultEna |
                            m4::kShcsrUsgFaultEna);
  std::memcpy(_sdata, _sidata, bytes_between(_sdata, _edata));
  // The control state (control_state.hpp): CCM on the board, SRAM under QEMU. Either section
  // empty: no access to its memory at all.
  std::memcpy(_scontrol_state, _sicontrol_state, bytes_between(_scontrol_state, _econtrol_state));
  std::memset(_scontrol_state_bss, 0, bytes_between(_scontrol_state_bss, _econtrol_state_bss));
  std::memset(_sbss, 0, bytes_between(_sbss, _ebss));
  protect_stack_guard();
  run_constructors();
}

extern "C" [[gnu::used, noreturn]] void comanip_main_returned() noexcept {
  comanip::board::halt(comanip::board::FaultCode::kMainReturned);
}

// The reset handler's literal RCC_AHB1ENR address and CCMDATARAMEN bit (a naked function takes
// basic assembly only, no operands): the drivers' register map's.
static_assert(comanip::drivers::stm32f4::memory_map::kRcc + offsetof(comanip::drivers::stm32f4::RccRegs, AHB1ENR) == 0x40023830u, "RCC_AHB1ENR address");
static_assert(comanip::drivers::stm32f4::rcc::kAhb1CcmDataRamEn == (1u << 20), "CCMDATARAMEN bit");

extern "C" [[gnu::naked]] void Reset_Handler() noexcept {
  __asm__(
      // CCM's clock on before anything touches the stack (on the board the stack is in CCM):
      // RCC_AHB1ENR.CCMDATARAMEN is 1 at reset, but the system bootloader clears the enable
      // registers before it jumps to an image (ST community, "Unexpected CCM state after using
      // the STM32F4 boot loader"), so it is set here, not assumed. RCC_AHB1ENR = 0x40023830
      // (RM0090 §7.3.10), bit 20.
      "movw r0, #0x3830\n"
      "movt r0, #0x4002\n"
      "ldr r1, [r0]\n"
      "orr r1, r1, #0x00100000\n"
      "str r1, [r0]\n"
      "dsb\n"
      "movw r0, #:lower16:_estack\n"
      "movt r0, #:upper16:_estack\n"
      "msr msp, r0\n"
      // CPACR (0xE000ED88) |= CP10, CP11 full access (bits 20..23).
      "movw r0, #0xED88\n"
      "movt r0, #0xE000\n"
      "ldr r1, [r0]\n"
      "orr r1, r1, #0x00F00000\n"
      "str r1, [r0]\n"
      "dsb\n"
      "isb\n"
      "bl comanip_startup\n"
      "bl main\n"
      "b comanip_main_returned\n");
}

// ---------------------------------------------------------------------------------------------
// The fault path. Entered from any exception without a handler: NMI, the four faults, and any
// interrupt that fires with no driver behind it. It does not trust the stack (a stack overflow
// into the guard is one way in): it takes the exception frame's address from the active stack
// pointer, then moves MSP back to the top of the stack (nothing returns from here) and records
// the fault with the frame's PC, if the frame lies inside the stack.

namespace {

comanip::board::FaultCode fault_code(std::uint32_t exception) {
  using comanip::board::FaultCode;
  switch (exception) {
    case 2: return FaultCode::kNmi;
    case 3: return FaultCode::kHardFault;
    case 4: return FaultCode::kMemManage;
    case 5: return FaultCode::kBusFault;
    case 6: return FaultCode::kUsageFault;
    default: return FaultCode::kUnexpectedException;
  }
}

}  // namespace

extern "C" [[gnu::used, noreturn]] void comanip_fault_entry(std::uint32_t frame) noexcept {
  namespace m4 = comanip::board::cortex_m4;
  const std::uint32_t exception = m4::active_exception();
  // Basic frame: r0 r1 r2 r3 r12 lr pc xpsr; the PC is word 6.
  const auto stack_lo = static_cast<std::uint32_t>(reinterpret_cast<std::uintptr_t>(_sstack));
  const auto stack_hi = static_cast<std::uint32_t>(reinterpret_cast<std::uintptr_t>(_estack));
  std::uint32_t pc = 0;
  if (frame % 4u == 0 && frame >= stack_lo && frame <= stack_hi - 32u) {
    pc = reinterpret_cast<const volatile std::uint32_t*>(static_cast<std::uintptr_t>(frame))[6];
  }
  comanip::board::latch_fault(fault_code(exception), exception, pc);
  comanip::board::safe_stop();
}

extern "C" [[gnu::naked]] void Default_Handler() noexcept {
  __asm__(
      "cpsid i\n"
      "tst lr, #4\n"  // EXC_RETURN bit 2: the frame is on PSP (1) or MSP (0)
      "ite eq\n"
      "mrseq r0, msp\n"
      "mrsne r0, psp\n"
      "movw r1, #:lower16:_estack\n"
      "movt r1, #:upper16:_estack\n"
      "msr msp, r1\n"
      "b comanip_fault_entry\n");
}
