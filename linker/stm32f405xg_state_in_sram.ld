/* STM32F405xG with the control state and the main stack in SRAM: for QEMU's netduinoplus2, which
 * has no CCM RAM (an access to 0x10000000 is a BusFault), and for the board's own image when it is
 * booted there (board/joint_ctrl_f405/README.md, "Under QEMU"). Otherwise identical to
 * stm32f405xg.ld: the same sections, the stack and its guard at the top of SRAM instead of CCM. */
INCLUDE stm32f405xg_memory.ld

MEMORY
{
  SRAM    (rw)  : ORIGIN = 0x20000000, LENGTH = 128K - _stack_size - _stack_guard_size
  STACK   (rw)  : ORIGIN = 0x20000000 + 128K - _stack_size - _stack_guard_size,
                  LENGTH = _stack_size + _stack_guard_size
}
REGION_ALIAS("CONTROL_STATE", SRAM);
_stack_ram_end = _sram_origin + _sram_size;

INCLUDE stm32f405xg_sections.ld
