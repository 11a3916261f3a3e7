/* STM32F405xG, the joint-controller board: the control state and the main stack (on which the
 * control interrupt runs) in CCM.
 *
 * The script is split so that the emulated variant can keep both in SRAM without a second copy
 * of the map: stm32f405xg_memory.ld (flash regions, parameter sectors, sizes) and
 * stm32f405xg_sections.ld (sections, stack, checks) are shared; an entry script names the RAM
 * regions. Link with -T <this file> -L <this folder> (for the INCLUDEs).
 *   stm32f405xg.ld                  control state and stack in CCM     (the board)
 *   stm32f405xg_state_in_sram.ld    control state and stack in SRAM    (QEMU netduinoplus2: no CCM)
 *
 * CCM here, from the bottom: the control state (CONTROL_STATE), free, the stack guard, the main
 * stack up to the top of CCM (STACK). An overflow of the stack runs into the guard (MPU, no
 * access), never into the control state. SRAM keeps .noinit, .data, .bss: the DMA buffers, the
 * CAN and debug queues, the main loop's data.
 */
INCLUDE stm32f405xg_memory.ld

MEMORY
{
  SRAM    (rw)  : ORIGIN = 0x20000000, LENGTH = 128K
  CCMRAM  (rw)  : ORIGIN = 0x10000000, LENGTH = 64K - _stack_size - _stack_guard_size
  STACK   (rw)  : ORIGIN = 0x10000000 + 64K - _stack_size - _stack_guard_size,
                  LENGTH = _stack_size + _stack_guard_size
}
REGION_ALIAS("CONTROL_STATE", CCMRAM);
_stack_ram_end = _ccm_origin + _ccm_size;

INCLUDE stm32f405xg_sections.ld
