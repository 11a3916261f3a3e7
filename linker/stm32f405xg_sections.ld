/* Sections of an STM32F405xG firmware image. Included by an entry script after the memory map
 * (stm32f405xg_memory.ld) and after a REGION_ALIAS naming CONTROL_STATE, the region that holds
 * the control state (CCMRAM on the board, SRAM on the emulated variant: QEMU has no CCM).
 *
 * SRAM layout, from the bottom:
 *   .noinit        fixed at 0x20000000, never cleared: the latched fault record survives a
 *                  watchdog (or any warm) reset, and a new image finds it at the same address
 *   .data          initialised data, copied from flash by the reset handler
 *   .bss           zeroed by the reset handler
 *   .control_state here only when CONTROL_STATE is SRAM (otherwise in CCM)
 *   (free)                                          -- end of the SRAM region
 *   .stack_guard   256 B, no access through the MPU: an overflowing stack faults (MemManage)
 *                  instead of silently overwriting .bss   -- the STACK region
 *   .stack         main stack (MSP), 8 KB, full descending, top = _estack = 0x20020000
 *
 * No heap: the firmware must not allocate (DESIGN.md §3: the step allocates nothing, Eigen runs
 * with EIGEN_NO_MALLOC). The heap is zero bytes, the symbol `end` that newlib's and libgloss's
 * _sbrk start from is not defined and the image links no system-call layer, so anything that
 * pulls malloc in fails to link; the ASSERT at the end says why.
 */

ENTRY(Reset_Handler)

/* _stack_size and _stack_guard_size: see stm32f405xg_memory.ld. */
_heap_size = 0;

SECTIONS
{
  /* Vector table first: the boot pins select main flash, aliased at 0x00000000, and the core
   * fetches the initial SP and the reset vector from there. VTOR needs the table aligned to its
   * size rounded up to a power of two (98 words = 392 B -> 512 B). */
  .isr_vector :
  {
    _svector = .;
    KEEP(*(.isr_vector))
    _evector = .;
  } > FLASH

  /* The firmware's identity (firmware/app/firmware_info.hpp) at a fixed offset, 0x188, right after
   * the vector table, so that a tool finds it in any .bin without the symbol table. Empty in
   * images that define none. */
  .firmware_info :
  {
    _sfirmware_info = .;
    KEEP(*(.firmware_info))
    _efirmware_info = .;
  } > FLASH

  .text :
  {
    . = ALIGN(4);
    *(.text .text.* .gnu.linkonce.t.*)
    *(.glue_7) *(.glue_7t) *(.vfp11_veneer) *(.v4_bx)
    KEEP(*(.init))
    KEEP(*(.fini))
    . = ALIGN(4);
    _etext = .;
  } > FLASH

  .rodata :
  {
    . = ALIGN(4);
    *(.rodata .rodata.* .gnu.linkonce.r.*)
    . = ALIGN(4);
  } > FLASH

  /* Unwind tables. The firmware is built with -fno-exceptions; what remains are the
   * "cannot unwind" entries of library objects, kept so that the image is well formed. */
  .ARM.extab :
  {
    *(.ARM.extab* .gnu.linkonce.armextab.*)
  } > FLASH

  .ARM.exidx :
  {
    __exidx_start = .;
    *(.ARM.exidx* .gnu.linkonce.armexidx.*)
    __exidx_end = .;
  } > FLASH

  /* Static constructors, run by the reset handler before main (preinit first, then init in
   * priority order). Destructors are kept for completeness; main never returns, so they never
   * run. */
  .preinit_array :
  {
    . = ALIGN(4);
    PROVIDE_HIDDEN(__preinit_array_start = .);
    KEEP(*(.preinit_array*))
    PROVIDE_HIDDEN(__preinit_array_end = .);
  } > FLASH

  .init_array :
  {
    . = ALIGN(4);
    PROVIDE_HIDDEN(__init_array_start = .);
    KEEP(*(SORT(.init_array.*)))
    KEEP(*(.init_array*))
    PROVIDE_HIDDEN(__init_array_end = .);
  } > FLASH

  .fini_array :
  {
    . = ALIGN(4);
    PROVIDE_HIDDEN(__fini_array_start = .);
    KEEP(*(SORT(.fini_array.*)))
    KEEP(*(.fini_array*))
    PROVIDE_HIDDEN(__fini_array_end = .);
  } > FLASH

  /* Not initialised at reset: the latched fault record (DESIGN.md §4: a latched fault survives a
   * watchdog reset). At power-on it holds noise; the record carries its own check word. First in
   * SRAM so that its address does not move with the size of .data/.bss. */
  .noinit (NOLOAD) :
  {
    _snoinit = .;
    KEEP(*(.noinit .noinit.*))
    . = ALIGN(8);
    _enoinit = .;
  } > SRAM

  /* Initialised data: runs in SRAM, its initial image is stored in flash after the constants. */
  .data :
  {
    . = ALIGN(4);
    _sdata = .;
    *(.data .data.* .gnu.linkonce.d.*)
    . = ALIGN(4);
    _edata = .;
  } > SRAM AT> FLASH
  _sidata = LOADADDR(.data);

  .bss :
  {
    . = ALIGN(4);
    _sbss = .;
    *(.bss .bss.* .gnu.linkonce.b.*)
    *(COMMON)
    . = ALIGN(4);
    _ebss = .;
  } > SRAM

  /* The control state: the law object and whatever the control interrupt owns, placed with
   * [[gnu::section(".control_state")]] (".ccmram" is accepted too). Initialised like .data (its
   * image is copied from flash at reset), so zero and non-zero initialisers both hold; this
   * costs as much flash as the state is large. Which RAM it runs in is the entry script's
   * choice (REGION_ALIAS CONTROL_STATE): CCM on the board (no DMA contention, zero wait
   * states), SRAM on QEMU. When the section is empty, the reset handler touches no CCM. */
  .control_state :
  {
    . = ALIGN(8);
    _scontrol_state = .;
    *(.control_state .control_state.*)
    *(.ccmram .ccmram.*)
    . = ALIGN(8);
    _econtrol_state = .;
  } > CONTROL_STATE AT> FLASH
  _sicontrol_state = LOADADDR(.control_state);

  /* Zero-sized heap, for tools that look for the symbols. No `end`, no `_end`: see the top. */
  _sheap = ALIGN(_ebss, 8);
  _eheap = _sheap + _heap_size;

  /* Guard and stack: the STACK region, the top of SRAM. If .data/.bss outgrow the SRAM region
   * below it, the link fails ("region SRAM overflowed"). */
  .stack_guard (NOLOAD) :
  {
    _stack_guard_start = .;
    . += _stack_guard_size;
    _stack_guard_end = .;
  } > STACK

  .stack (NOLOAD) :
  {
    _sstack = .;            /* stack limit: the lowest address the stack may use */
    . += _stack_size;
    _estack = .;            /* initial MSP (vector table word 0) */
  } > STACK

  .ARM.attributes 0 : { *(.ARM.attributes) }
}

ASSERT(_svector == ORIGIN(FLASH), "the vector table must sit at the start of flash")
ASSERT(_evector - _svector == 392, "the STM32F405 vector table is 16 + 82 words")
ASSERT(_sfirmware_info == ORIGIN(FLASH) + 392, "the firmware info must follow the vector table")
ASSERT(_efirmware_info == _sfirmware_info || _efirmware_info - _sfirmware_info == 104,
       "one FirmwareInfo (104 B) at most")
ASSERT(_snoinit == ORIGIN(SRAM), ".noinit must stay at the start of SRAM")
ASSERT(_eheap <= _stack_guard_start, "data + bss run into the stack reservation")
ASSERT(_stack_guard_start % _stack_guard_size == 0, "the stack guard must be aligned to its size (MPU)")
ASSERT(_estack == ORIGIN(SRAM) + 128K, "the stack must end at the top of SRAM")
ASSERT(!DEFINED(malloc) && !DEFINED(_malloc_r),
       "the firmware must not allocate, yet something pulled in malloc: see the .map's archive members")
