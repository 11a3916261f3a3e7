# The joint-controller board (STM32F405ZG): comanip_joint_ctrl_f405.elf, plus .bin/.hex for the
# flasher, the .map, and a memory budget check. See README.md.
set(image comanip_joint_ctrl_f405)
set(linker_dir ${PROJECT_SOURCE_DIR}/linker)
set(linker_script ${linker_dir}/stm32f405xg.ld)
set(out_dir ${CMAKE_CURRENT_BINARY_DIR})

# Memory budget of the image (flash: text + data; RAM: data + bss without the stack reservation).
# README.md "Budgets" has the figures and the command that gives each.
set(COMANIP_F405_FLASH_BUDGET 131072 CACHE STRING "Flash budget of the F405 image, bytes")
set(COMANIP_F405_RAM_BUDGET 32768 CACHE STRING "RAM budget of the F405 image, bytes")
# The main stack reservation is 16 KB (the gate's check nests 5.7 KB deep in the main loop) and the
# budget stays half of it: the other half is the margin for what the report cannot see (indirect
# calls, the interrupt nesting of a fault).
set(COMANIP_F405_STACK_RESERVATION 16384 CACHE STRING "Main stack reservation of the F405 image, bytes")
set(COMANIP_F405_STACK_BUDGET 8192 CACHE STRING "Worst-case stack budget of the F405 image, bytes")

# Build id: git state and first build time, regenerated at every build (only rewritten when the
# git state changes, so an unchanged tree relinks nothing).
set(build_id_header ${CMAKE_CURRENT_BINARY_DIR}/generated/comanip_build_id.h)
add_custom_target(${image}_build_id
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DOUT=${build_id_header}
          -DVERSION=${PROJECT_VERSION} -P ${PROJECT_SOURCE_DIR}/cmake/build_id.cmake
  BYPRODUCTS ${build_id_header}
  COMMENT "${image}: build id"
  VERBATIM)

# The CAN node id of this board (docs/can-protocol.md: 1..31; several arms on one bus).
set(COMANIP_F405_CAN_NODE 1 CACHE STRING "CAN node id of the F405 image (1..31)")
if(NOT COMANIP_F405_CAN_NODE MATCHES "^[0-9]+$" OR COMANIP_F405_CAN_NODE LESS 1 OR COMANIP_F405_CAN_NODE GREATER 31)
  message(FATAL_ERROR "COMANIP_F405_CAN_NODE=${COMANIP_F405_CAN_NODE}: a node id 1..31")
endif()
# The passivity gate on the board (README.md, "Budgets"): without it every gain change is refused.
option(COMANIP_F405_PASSIVITY_GATE "Link the passivity gate into the F405 image" ON)

# The image's own code, compiled once: linked into the board image (control state and stack in
# CCM) and into the image QEMU boots (the same objects, both in SRAM: QEMU has no CCM; see the
# boot test at the end).
add_library(${image}_objects OBJECT
  ${PROJECT_SOURCE_DIR}/board/stm32f405/startup.cpp
  ${PROJECT_SOURCE_DIR}/board/stm32f405/fault_latch.cpp
  board_io.cpp
  can_link.cpp
  param_flash_f405.cpp
  firmware_info.cpp
  main.cpp
)
target_compile_definitions(${image}_objects PRIVATE
  COMANIP_F405_CAN_NODE=${COMANIP_F405_CAN_NODE}
  COMANIP_F405_PASSIVITY_GATE=$<BOOL:${COMANIP_F405_PASSIVITY_GATE}>)
add_dependencies(${image}_objects ${image}_build_id)
target_include_directories(${image}_objects PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
# The layers it uses (the drivers, board/stm32f405, the law and the application) are linked from
# cmake/layers.json.
# The board's own code at -O2, like the control code (the interrupt path runs here too).
target_compile_options(${image}_objects PRIVATE -O2)
# Link-time optimisation of the board's images, off by default (the image fits its budget
# without): with it, template instances are built once instead of once per object and functions
# merge across files (README.md, "Budgets", has the size either way). -ffat-lto-objects: the same
# objects also hold regular code, which every other image links (the emulated images and the
# target tests: the toolchain's -fno-lto), so they run what they ran.
option(COMANIP_F405_LTO "Link-time optimise the F405 image" OFF)
# Per-function stack frames and call graphs (.su, .ci) of everything the image's own code comes
# from, for the worst-case stack report below. No effect on the code. Without LTO GCC writes
# them next to each object; with LTO the link writes them for the code it generates, next to the
# image (<image>.elf.ltrans0.ltrans.ci: one partition, so one file).
set(callgraph_flags -fstack-usage -fcallgraph-info=su)
# These objects are compiled without a compiler launcher: ccache does not keep the .su and .ci
# files beside a cached object, so a cache hit would leave the report without its call graphs
# ("stack root ... not found").
foreach(t ${image}_objects comanip_law comanip_app comanip_drivers_stm32f4)
  target_compile_options(${t} PRIVATE ${callgraph_flags})
  set_target_properties(${t} PROPERTIES C_COMPILER_LAUNCHER "" CXX_COMPILER_LAUNCHER "")
  if(COMANIP_F405_LTO)
    target_compile_options(${t} PRIVATE -flto -ffat-lto-objects)
  endif()
endforeach()
if(COMANIP_F405_LTO)
  set(callgraph_arg "-DCALLGRAPH_FILES=${out_dir}/${image}.elf.ltrans0.ltrans.ci")
else()
  set(callgraph_dirs
    ${CMAKE_CURRENT_BINARY_DIR}/CMakeFiles/${image}_objects.dir
    ${PROJECT_BINARY_DIR}/firmware/CMakeFiles/comanip_law.dir
    ${PROJECT_BINARY_DIR}/firmware/CMakeFiles/comanip_app.dir
    ${PROJECT_BINARY_DIR}/drivers/CMakeFiles/comanip_drivers_stm32f4.dir)
  string(REPLACE ";" "$<SEMICOLON>" callgraph_dirs_arg "${callgraph_dirs}")
  set(callgraph_arg "-DCALLGRAPH_DIRS=${callgraph_dirs_arg}")
endif()
# What can be on the stack at once: the main loop preempted by the control interrupt; the startup
# (constructors) before it; the fault path, which restarts at the top of the stack.
set(stack_chains "main+isr=main+DMA2_Stream0_IRQHandler$<SEMICOLON>startup=comanip_startup$<SEMICOLON>fault=comanip_fault_entry")
comanip_warnings(${image}_objects)

# An image of those objects, linked with the given entry script.
# No crt0/crti/crtbegin: startup.cpp is the C runtime start (it runs the init arrays itself).
# No system-call layer (neither nosys nor rdimon): the image needs none, and whatever would
# (malloc, printf, exit) then fails to link instead of shipping a silent one.
function(comanip_f405_image target script)
  add_executable(${target})
  set_target_properties(${target} PROPERTIES SUFFIX ".elf")
  target_link_libraries(${target} PRIVATE ${image}_objects)
  target_link_options(${target} PRIVATE
    # Before the script: stm32f405xg_memory.ld takes it if DEFINED (16 KB, see the budget above).
    -Wl,--defsym=_stack_size=${COMANIP_F405_STACK_RESERVATION}
    -nostartfiles
    -T${script}
    -L${linker_dir}
    -Wl,-Map=${out_dir}/${target}.map
    -Wl,--print-memory-usage
    -Wl,--fatal-warnings
  )
  if(COMANIP_F405_LTO)
    # After the toolchain's -fno-lto, so it wins. One partition: the whole image is optimised as
    # one unit and the call graph for the stack report is one file. The warnings (and -Werror)
    # apply to the code the link generates too.
    target_link_options(${target} PRIVATE -flto -flto-partition=one ${callgraph_flags})
    comanip_link_warnings(${target})
  endif()
  set_property(TARGET ${target} APPEND PROPERTY LINK_DEPENDS
    ${script}
    ${linker_dir}/stm32f405xg_memory.ld
    ${linker_dir}/stm32f405xg_sections.ld
  )
endfunction()

# The board's image: control state and main stack in CCM (linker/stm32f405xg.ld).
comanip_f405_image(${image} ${linker_script})
# The same objects with both in SRAM, for QEMU's netduinoplus2 (no CCM there: the board image's
# first push onto its CCM stack is a BusFault under QEMU). Only the boot test runs it; built with
# ALL so that the test finds it.
comanip_f405_image(${image}_in_sram ${linker_dir}/stm32f405xg_state_in_sram.ld)

# .bin/.hex and the budget check, as build outputs of their own: if the check fails, its stamp
# is missing and the next build runs it (and fails) again.
set(check_script ${PROJECT_SOURCE_DIR}/cmake/check_size.cmake)
add_custom_command(
  OUTPUT ${out_dir}/${image}.bin ${out_dir}/${image}.hex ${out_dir}/${image}.size_ok
  COMMAND ${CMAKE_OBJCOPY} -O binary $<TARGET_FILE:${image}> ${out_dir}/${image}.bin
  COMMAND ${CMAKE_OBJCOPY} -O ihex $<TARGET_FILE:${image}> ${out_dir}/${image}.hex
  COMMAND ${CMAKE_COMMAND}
          -DELF=$<TARGET_FILE:${image}>
          -DSIZE_TOOL=${CMAKE_SIZE}
          -DFLASH_BUDGET=${COMANIP_F405_FLASH_BUDGET}
          -DRAM_BUDGET=${COMANIP_F405_RAM_BUDGET}
          "-DRESERVED_SECTIONS=.stack$<SEMICOLON>.stack_guard"
          -DBIN=${out_dir}/${image}.bin
          -DBIN_LIMIT=786432
          -DSTAMP=${out_dir}/${image}.size_ok
          ${callgraph_arg}
          -DSTACK_BUDGET=${COMANIP_F405_STACK_BUDGET}
          -DSTACK_CHAINS=${stack_chains}
          -P ${check_script}
  DEPENDS ${image} ${check_script}
  COMMENT "${image}: .bin, .hex, size and worst-case stack against the budget"
  VERBATIM
)
add_custom_target(${image}_image ALL
  DEPENDS ${out_dir}/${image}.bin ${out_dir}/${image}.hex ${out_dir}/${image}.size_ok)

# The real image under QEMU's netduinoplus2 (README.md, "Under QEMU"): not part of ALL, run with
#   cmake --build <dir> --target comanip_joint_ctrl_f405_qemu_boot
find_program(COMANIP_QEMU_SYSTEM_ARM qemu-system-arm)
if(COMANIP_QEMU_SYSTEM_ARM)
  add_custom_target(${image}_qemu_boot
    COMMAND ${CMAKE_COMMAND} -DQEMU=${COMANIP_QEMU_SYSTEM_ARM} -DELF=$<TARGET_FILE:${image}_in_sram>
            -P ${CMAKE_CURRENT_SOURCE_DIR}/qemu_boot_check.cmake
    DEPENDS ${image}_in_sram
    COMMENT "${image}: boot under QEMU netduinoplus2"
    VERBATIM)
endif()

# Flashing with an ST-Link (README.md, "Flashing"): not part of ALL, run with
#   cmake --build <dir> --target comanip_joint_ctrl_f405_flash
# OpenOCD (Debian's openocd) programs the ELF's sections, verifies them and resets the board. Only
# the sectors the image occupies are erased: the parameter sectors A/B (10, 11) keep the saved set.
find_program(COMANIP_OPENOCD openocd)
set(COMANIP_OPENOCD_INTERFACE interface/stlink.cfg CACHE STRING "OpenOCD interface script of the debug probe")
if(COMANIP_OPENOCD)
  add_custom_target(${image}_flash
    COMMAND ${COMANIP_OPENOCD} -f ${COMANIP_OPENOCD_INTERFACE} -f target/stm32f4x.cfg
            -c "program $<TARGET_FILE:${image}> verify reset exit"
    DEPENDS ${image}
    COMMENT "${image}: flashing through OpenOCD (${COMANIP_OPENOCD_INTERFACE})"
    USES_TERMINAL
    VERBATIM)
else()
  add_custom_target(${image}_flash
    COMMAND ${CMAKE_COMMAND} -E echo "openocd not found: apt-get install openocd, then configure again"
    COMMAND ${CMAKE_COMMAND} -E false
    VERBATIM)
endif()
