// Where the control interrupt's state lives: CCM on the board, SRAM under QEMU (the entry linker
// script decides, linker/stm32f405xg.ld and linker/stm32f405xg_state_in_sram.ld).
//
// CCM is the core's own 64 KB: zero wait states and no contention with the DMA streams that fill
// the ADC buffers in SRAM during the step, so the step's timing does not depend on the DMA's
// traffic. It is reachable by the CPU's data bus only: nothing a DMA stream reads or writes may be
// placed there (the ADC buffers stay in SRAM, board_io.cpp).
//
//   COMANIP_CONTROL_STATE       zeroed at reset, then constructed by the static constructors:
//                               for objects with a constructor or a zero initialiser. Costs no
//                               flash. A non-zero constant initialiser is a compile error (GCC
//                               gives a section named ".bss.*" no contents), not a lost value.
//   COMANIP_CONTROL_STATE_DATA  initialised from a flash image like .data: for the few scalars
//                               that start non-zero; costs their size in flash.
#pragma once

#define COMANIP_CONTROL_STATE [[gnu::section(".bss.control_state")]]
#define COMANIP_CONTROL_STATE_DATA [[gnu::section(".control_state")]]
