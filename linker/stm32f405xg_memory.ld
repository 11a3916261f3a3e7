/* STM32F405xG memory map (RM0090 §2.3 memory map, §3.3 flash organisation; DS8626 for the
 * F405ZG: 1 MB flash, 192 KB RAM of which 64 KB is CCM).
 *
 * Included by the entry scripts (stm32f405xg.ld, stm32f405xg_state_in_sram.ld). This file holds
 * the flash regions and the sizes; an entry script adds the RAM regions (SRAM, CONTROL_RAM,
 * STACK: where the control state and the main stack go is its choice) and then the sections.
 *
 * Flash sectors (bank of 12): 0-3 are 16 KB, 4 is 64 KB, 5-11 are 128 KB.
 *   0x08000000 - 0x080BFFFF  sectors 0-9   768 KB  code and constant data         (FLASH)
 *   0x080C0000 - 0x080DFFFF  sector 10     128 KB  parameter set A                (PARAM_A)
 *   0x080E0000 - 0x080FFFFF  sector 11     128 KB  parameter set B                (PARAM_B)
 * The parameter sectors are their own regions so that nothing the linker places can land in
 * them: erasing one (which stalls the flash for seconds, docs/board-firmware.md) must never touch code.
 *
 * RAM:
 *   0x20000000 - 0x2001FFFF  SRAM1 112 KB + SRAM2 16 KB, contiguous, reachable by the DMA
 *                            controllers (ADC buffers must live here).
 *   0x10000000 - 0x1000FFFF  CCM 64 KB, core data bus only: no DMA, no instruction fetch,
 *                            zero wait states and no contention with the DMA's bus traffic for
 *                            the CPU. For the control state and the main stack (the control
 *                            interrupt runs on it): nothing a DMA stream reads or writes may
 *                            live there. Enabled at reset (RCC_AHB1ENR.CCMDATARAMEN = 1).
 *                            QEMU's netduinoplus2 has no CCM (a BusFault at 0x10000000).
 * The main stack and its guard are a region of their own (STACK, at the top of its RAM) so that
 * the linker's memory-usage report shows what the data use rather than the reservation.
 */

/* Main stack reservation; a board may override it with -Wl,--defsym=_stack_size=<bytes> (a
 * multiple of the guard size, so that the guard stays aligned for the MPU). The control
 * interrupt runs on this stack too (no PSP, no RTOS). */
_stack_size = DEFINED(_stack_size) ? _stack_size : 8K;
/* Stack guard: one MPU region, so a power of two >= 32 B with its base aligned to its size. */
_stack_guard_size = 256;

/* The two RAMs, for the entry scripts' regions. */
_sram_origin = 0x20000000;
_sram_size   = 128K;
_ccm_origin  = 0x10000000;
_ccm_size    = 64K;

MEMORY
{
  FLASH   (rx)  : ORIGIN = 0x08000000, LENGTH = 768K
  PARAM_A (r)   : ORIGIN = 0x080C0000, LENGTH = 128K
  PARAM_B (r)   : ORIGIN = 0x080E0000, LENGTH = 128K
}

/* Parameter storage A/B for the flash driver: address range and sector number (FLASH_CR.SNB). */
_param_a_start  = ORIGIN(PARAM_A);
_param_a_end    = ORIGIN(PARAM_A) + LENGTH(PARAM_A);
_param_a_sector = 10;
_param_b_start  = ORIGIN(PARAM_B);
_param_b_end    = ORIGIN(PARAM_B) + LENGTH(PARAM_B);
_param_b_sector = 11;

/* Code and constant data end here at the latest (the FLASH region's end). */
_code_flash_end = ORIGIN(FLASH) + LENGTH(FLASH);
