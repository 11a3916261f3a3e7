/* STM32F405xG with the control state in SRAM: for QEMU's netduinoplus2, which has no CCM RAM
 * (an access to 0x10000000 is a BusFault). Otherwise identical to stm32f405xg.ld. */
INCLUDE stm32f405xg_memory.ld
REGION_ALIAS("CONTROL_STATE", SRAM);
INCLUDE stm32f405xg_sections.ld
