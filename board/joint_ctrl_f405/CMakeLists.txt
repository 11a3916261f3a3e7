# The joint-controller board (STM32F405ZG): comanip_joint_ctrl_f405.elf, plus .bin/.hex for the
# flasher, the .map, and a memory budget check. See README.md.
set(image comanip_joint_ctrl_f405)
set(linker_dir ${PROJECT_SOURCE_DIR}/linker)
set(linker_script ${linker_dir}/stm32f405xg.ld)
set(out_dir ${CMAKE_CURRENT_BINARY_DIR})

# Memory budget of the image (flash: text + data; RAM: data + bss without the stack reservation).
set(COMANIP_F405_FLASH_BUDGET 65536 CACHE STRING "Flash budget of the F405 image, bytes")
set(COMANIP_F405_RAM_BUDGET 32768 CACHE STRING "RAM budget of the F405 image, bytes")

add_executable(${image}
  startup.cpp
  fault_latch.cpp
  main.cpp
)
set_target_properties(${image} PROPERTIES SUFFIX ".elf")
target_link_libraries(${image} PRIVATE comanip_firmware)
comanip_warnings(${image})
# No crt0/crti/crtbegin: startup.cpp is the C runtime start (it runs the init arrays itself).
# No system-call layer (neither nosys nor rdimon): the image needs none, and whatever would
# (malloc, printf, exit) then fails to link instead of shipping a silent one.
target_link_options(${image} PRIVATE
  -nostartfiles
  -T${linker_script}
  -L${linker_dir}
  -Wl,-Map=${out_dir}/${image}.map
  -Wl,--print-memory-usage
  -Wl,--fatal-warnings
)
set_property(TARGET ${image} APPEND PROPERTY LINK_DEPENDS
  ${linker_script}
  ${linker_dir}/stm32f405xg_memory.ld
  ${linker_dir}/stm32f405xg_sections.ld
)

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
          -P ${check_script}
  DEPENDS ${image} ${check_script}
  COMMENT "${image}: .bin, .hex, size against the budget"
  VERBATIM
)
add_custom_target(${image}_image ALL
  DEPENDS ${out_dir}/${image}.bin ${out_dir}/${image}.hex ${out_dir}/${image}.size_ok)
