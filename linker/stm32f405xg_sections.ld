/* Sections of an STM32F405xG firmware image. Included by an entry script after the memory map
 * (stm32f405xg_memory.ld), after the RAM regions SRAM and STACK, and after a REGION_ALIAS naming
 * CONTROL_STATE, the region that holds the control state (CCM on the board, SRAM on the emulated
 * variant: QEMU has no CCM). The entry script also sets _stack_ram_end, the top of the RAM that
 * holds STACK.
 *
 * SRAM layout, from the bottom:
 *   .noinit              fixed at 0x20000000, never cleared: the latched fault record survives
 *                        a watchdog (or any warm) reset, and a new image finds it at the same
 *                        address
 *   .control_state*      here only when CONTROL_STATE is SRAM (otherwise in CCM)
 *   .data                initialised data, copied from flash by the reset handler
 *   .bss                 zeroed by the reset handler
 *   (free)                                          -- end of the SRAM region
 * and at the top of the STACK region's RAM (CCM on the board, SRAM under QEMU):
 *   .stack_guard   256 B, no access through the MPU: an overflowing stack faults (MemManage)
 *                  instead of silently overwriting what lies below
 *   .stack         main stack (MSP), 8 KB unless the board sets _stack_size, full descending,
 *                  top = _estack = _stack_ram_end
 *
 * No heap: the firmware must not allocate (docs/architecture.md: the step allocates nothing, Eigen runs
 * with EIGEN_NO_MALLOC). The heap is zero bytes, the symbol `end` that newlib's and libgloss's
 * _sbrk start from is not defined and the image links no system-call layer, so any kept code
 * that calls malloc fails the link; the ASSERT on .heap_code at the end says why.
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

  /* The heap's code, where an image keeps it: this must stay empty (ASSERT at the end). An object
   * may reference malloc from code the link then discards (GCC can emit an unused out-of-line
   * copy of Eigen's aligned_malloc at -Os), which pulls newlib's malloc objects into the link
   * without keeping their code; only kept code counts. Listed before .text: the first output
   * section whose pattern matches takes an input section. */
  .heap_code :
  {
    *libc_nano.a:lib_a-malloc.o(.text .text.*)
    *libc_nano.a:lib_a-nano-mallocr.o(.text .text.*)
    *libc_nano.a:lib_a-callocr.o(.text .text.*)
    *libc_nano.a:lib_a-reallocr.o(.text .text.*)
    *libc_nano.a:lib_a-sbrkr.o(.text .text.*)
    *libc.a:lib_a-malloc.o(.text .text.*)
    *libc.a:lib_a-mallocr.o(.text .text.*)
    *libc.a:lib_a-sbrkr.o(.text .text.*)
    *(.text.malloc .text._malloc_r .text.calloc .text._calloc_r .text.realloc .text._realloc_r)
    *(.text.free .text._free_r .text._sbrk .text._sbrk_r)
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

  /* Not initialised at reset: the latched fault record (docs/board-firmware.md: a latched fault survives a
   * watchdog reset). At power-on it holds noise; the record carries its own check word. First in
   * SRAM so that its address does not move with the size of .data/.bss. */
  .noinit (NOLOAD) :
  {
    _snoinit = .;
    KEEP(*(.noinit .noinit.*))
    . = ALIGN(8);
    _enoinit = .;
  } > SRAM

  /* The control state: the application with the law, and whatever else the control interrupt
   * owns. Which RAM it lives in is the entry script's choice (REGION_ALIAS CONTROL_STATE): CCM on
   * the board (zero wait states, no contention with the DMA's bus traffic), SRAM on QEMU. Two
   * sections, so that the usual case costs no flash:
   *   COMANIP_CONTROL_STATE (board/stm32f405/control_state.hpp), the input section
   *     .bss.control_state: zeroed at reset like .bss, then the constructors run; GCC gives
   *     a name starting ".bss." no contents, so a non-zero constant initialiser there is a
   *     compile error rather than a value silently lost.
   *   [[gnu::section(".control_state")]]: initialised like .data, its image copied from flash at
   *     reset (costs as much flash as it is large).
   * Listed before .bss in this script: an input section goes to the first output section whose
   * pattern matches, and .bss's ".bss.*" would take .bss.control_state. When both are empty, the
   * reset handler touches no CONTROL_STATE memory at all. */
  .control_state_bss (NOLOAD) :
  {
    . = ALIGN(8);
    _scontrol_state_bss = .;
    *(.bss.control_state .bss.control_state.*)
    . = ALIGN(8);
    _econtrol_state_bss = .;
  } > CONTROL_STATE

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

  /* Zero-sized heap, for tools that look for the symbols. No `end`, no `_end`: see the top. */
  _sheap = ALIGN(_ebss, 8);
  _eheap = _sheap + _heap_size;

  /* Guard and stack: the STACK region, the top of CCM on the board (of SRAM under QEMU). If what
   * shares that RAM outgrows the region below it, the link fails ("region ... overflowed"). */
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
ASSERT(_stack_ram_end != _sram_origin + _sram_size || _eheap <= _stack_guard_start,
       "data + bss run into the stack reservation")
ASSERT(_stack_guard_start % _stack_guard_size == 0, "the stack guard must be aligned to its size (MPU)")
ASSERT(_estack == _stack_ram_end, "the stack must end at the top of its RAM")
ASSERT(_stack_ram_end == _sram_origin + _sram_size || _stack_ram_end == _ccm_origin + _ccm_size,
       "the stack must be in SRAM or in CCM")
ASSERT(SIZEOF(.heap_code) == 0,
       "the firmware must not allocate, yet the image keeps malloc's code: see the .map's archive members and .heap_code")
