# comanip_qemu_image(<name> SOURCES <src>... [LIBS <lib>...] [STACK <bytes>] [FAULT_LATCH board|semihosted])
#
# An image for QEMU 7.2's netduinoplus2 (STM32F405, board/qemu_netduinoplus2/README.md): the
# board's startup and vector table (board/stm32f405/startup.cpp), linked like the board
# image but with linker/stm32f405xg_state_in_sram.ld (QEMU has no CCM), no system-call layer and
# no heap (malloc fails the link), plus the emulated board's support library (semihosting,
# USART1, SysTick, TIM2, formatting). FAULT_LATCH board (default) links the board's fault latch
# (a fault waits in safe_stop()); semihosted links board/qemu_netduinoplus2/semihosted_fault.cpp
# (a fault is printed and ends the emulation with status 120). STACK overrides the 8 KB main
# stack (a multiple of 256). Writes <name>.elf and <name>.map.
function(comanip_qemu_image name)
  cmake_parse_arguments(arg "" "STACK;FAULT_LATCH" "SOURCES;LIBS" ${ARGN})
  set(linker_dir ${PROJECT_SOURCE_DIR}/linker)
  if(NOT arg_FAULT_LATCH OR arg_FAULT_LATCH STREQUAL "board")
    set(fault_objects comanip_qemu_fault_board)
  elseif(arg_FAULT_LATCH STREQUAL "semihosted")
    set(fault_objects comanip_qemu_fault_semihosted)
  else()
    message(FATAL_ERROR "comanip_qemu_image(${name}): FAULT_LATCH is board or semihosted")
  endif()
  # The object libraries are board/qemu_netduinoplus2/CMakeLists.txt's.
  add_executable(${name} ${arg_SOURCES} $<TARGET_OBJECTS:comanip_qemu_startup>
                 $<TARGET_OBJECTS:${fault_objects}>)
  set_target_properties(${name} PROPERTIES SUFFIX ".elf")
  target_link_libraries(${name} PRIVATE ${arg_LIBS} comanip_qemu_support)
  comanip_warnings(${name})
  target_link_options(${name} PRIVATE
    -nostartfiles
    -T${linker_dir}/stm32f405xg_state_in_sram.ld
    -L${linker_dir}
    -Wl,-Map=$<TARGET_FILE_DIR:${name}>/${name}.map
    -Wl,--fatal-warnings)
  if(arg_STACK)
    target_link_options(${name} PRIVATE -Wl,--defsym=_stack_size=${arg_STACK})
  endif()
  set_property(TARGET ${name} APPEND PROPERTY LINK_DEPENDS
    ${linker_dir}/stm32f405xg_state_in_sram.ld
    ${linker_dir}/stm32f405xg_memory.ld
    ${linker_dir}/stm32f405xg_sections.ld)
endfunction()
