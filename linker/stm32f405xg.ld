/* STM32F405xG, the joint-controller board: the control state runs in CCM.
 *
 * The script is split so that the emulated variant can move the control state to SRAM without a
 * second copy of the map: stm32f405xg_memory.ld (regions, parameter sectors) and
 * stm32f405xg_sections.ld (sections, stack, checks) are shared; an entry script only names the
 * region of the control state. Link with -T <this file> -L <this folder> (for the INCLUDEs).
 *   stm32f405xg.ld                  control state in CCM     (the board)
 *   stm32f405xg_state_in_sram.ld    control state in SRAM    (QEMU netduinoplus2: no CCM)
 */
INCLUDE stm32f405xg_memory.ld
REGION_ALIAS("CONTROL_STATE", CCMRAM);
INCLUDE stm32f405xg_sections.ld
