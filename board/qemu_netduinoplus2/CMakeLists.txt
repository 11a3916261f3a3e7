# The emulated joint controller for QEMU 7.2 `-M netduinoplus2` (an STM32F405), see README.md:
#   comanip_qemu_netduinoplus2.elf  the board's firmware with the control step run from SysTick on
#                                   synthetic inputs, output on USART1, exit through semihosting
#                                   (+ .bin, .map, and the product's memory budget check)
#   comanip_qemu_bench.elf          instruction count of one control step (docs/target-benchmarks.md)
#   comanip_qemu_app_bench.elf      instruction count of the application's step around it
#   comanip_qemu_passivity_bench.elf  instruction count and stack of one passivity check
#                                   (docs/passivity.md §6)
# The target tests (tests/target, label `target`) run them in QEMU from the host tree.
include(${PROJECT_SOURCE_DIR}/cmake/comanip_qemu.cmake)

# What the emulated images share: semihosting, the few peripherals QEMU models, formatting.
add_library(comanip_qemu_support STATIC
  semihosting.cpp
  emulated_board.cpp
  text_format.cpp
)
target_compile_options(comanip_qemu_support PRIVATE -O2)
comanip_warnings(comanip_qemu_support)

# The board's startup and vector table, and the two fault latches (cmake/comanip_qemu.cmake),
# compiled once for all the emulated images.
add_library(comanip_qemu_startup OBJECT ${PROJECT_SOURCE_DIR}/board/stm32f405/startup.cpp)
add_library(comanip_qemu_fault_board OBJECT ${PROJECT_SOURCE_DIR}/board/stm32f405/fault_latch.cpp)
add_library(comanip_qemu_fault_semihosted OBJECT semihosted_fault.cpp)
foreach(objects comanip_qemu_startup comanip_qemu_fault_board comanip_qemu_fault_semihosted)
  target_include_directories(${objects} PRIVATE ${PROJECT_SOURCE_DIR})
  comanip_warnings(${objects})
endforeach()

set(COMANIP_QEMU_STEPS 1000 CACHE STRING "Control steps the emulated image runs before it exits")
# ctest target_step_instructions fails when the worst step of the bench's path-coverage set takes
# more (docs/target-benchmarks.md §1 has the figures; 0 turns the check off). The product's budget
# is 1,100; the step measures 1,318 at its worst (every joint at its limit), so until the step is
# cut to the budget the limit stands just above that, as a guard against regressions, not as the
# budget.
set(COMANIP_STEP_INSTRUCTION_LIMIT 1330 CACHE STRING
    "If > 0, the benchmark image fails when the worst control step takes more instructions than this")

set(image comanip_qemu_netduinoplus2)
comanip_qemu_image(${image} SOURCES main.cpp FAULT_LATCH board)
target_compile_definitions(${image} PRIVATE COMANIP_QEMU_STEPS=${COMANIP_QEMU_STEPS})

comanip_qemu_image(comanip_qemu_bench SOURCES bench_main.cpp FAULT_LATCH semihosted)
target_compile_definitions(comanip_qemu_bench PRIVATE
  COMANIP_STEP_INSTRUCTION_LIMIT=${COMANIP_STEP_INSTRUCTION_LIMIT})

# Instruction count of the control interrupt's application step (JointController::step: the law
# and the supervisor around it), armed, nominal and at the soft limits (docs/target-benchmarks.md §1).
# ctest target_app_step_instructions fails above COMANIP_APP_STEP_INSTRUCTION_LIMIT: a guard
# against regressions set just above the measured worst case, not a budget.
set(COMANIP_APP_STEP_INSTRUCTION_LIMIT 3600 CACHE STRING
    "If > 0, the application bench fails when the worst JointController::step takes more instructions than this")
comanip_qemu_image(comanip_qemu_app_bench SOURCES bench_app_main.cpp FAULT_LATCH semihosted LIBS comanip_app)
target_compile_definitions(comanip_qemu_app_bench PRIVATE
  COMANIP_APP_STEP_INSTRUCTION_LIMIT=${COMANIP_APP_STEP_INSTRUCTION_LIMIT})

# Instruction count, stack and verdicts of one passivity check (firmware/passivity/, the gate a
# parameter write goes through) on the board grid, docs/passivity.md §6. Linked like the board's
# images, without a heap: the check must not need malloc.
comanip_qemu_image(comanip_qemu_passivity_bench SOURCES bench_passivity_main.cpp FAULT_LATCH semihosted)

# The emulated image against the product's budget (COMANIP_F405_FLASH_BUDGET, _RAM_BUDGET): it carries the
# product's code plus USART1, SysTick and formatting.
set(out_dir ${CMAKE_CURRENT_BINARY_DIR})
set(check_script ${PROJECT_SOURCE_DIR}/cmake/check_size.cmake)
add_custom_command(
  OUTPUT ${out_dir}/${image}.bin ${out_dir}/${image}.size_ok
  COMMAND ${CMAKE_OBJCOPY} -O binary $<TARGET_FILE:${image}> ${out_dir}/${image}.bin
  COMMAND ${CMAKE_COMMAND}
          -DELF=$<TARGET_FILE:${image}>
          -DSIZE_TOOL=${CMAKE_SIZE}
          -DFLASH_BUDGET=${COMANIP_F405_FLASH_BUDGET}
          -DRAM_BUDGET=${COMANIP_F405_RAM_BUDGET}
          "-DRESERVED_SECTIONS=.stack$<SEMICOLON>.stack_guard"
          -DBIN=${out_dir}/${image}.bin
          -DBIN_LIMIT=786432
          -DSTAMP=${out_dir}/${image}.size_ok
          -P ${check_script}
  DEPENDS ${image} ${check_script}
  COMMENT "${image}: .bin, size against the budget"
  VERBATIM
)
add_custom_target(${image}_image ALL DEPENDS ${out_dir}/${image}.bin ${out_dir}/${image}.size_ok)
