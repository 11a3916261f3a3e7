# The linker script's no-heap guard (linker/stm32f405xg_sections.ld, .heap_code): an image whose
# kept code calls malloc must fail to link, with the guard's message; the same image without the
# call must link. cmake -P script, run by ctest target_link_refuses_a_heap:
#   cmake -DCXX=arm-none-eabi-g++ -DLINKER_DIR=<linker/> -DSOURCE=<uses_heap.cpp> -DWORK=<dir> -P heap_guard_check.cmake
cmake_minimum_required(VERSION 3.25)
foreach(var CXX LINKER_DIR SOURCE WORK)
  if(NOT DEFINED ${var})
    message(FATAL_ERROR "heap_guard_check.cmake: ${var} is not set")
  endif()
endforeach()
file(MAKE_DIRECTORY "${WORK}")
set(flags -mcpu=cortex-m4 -mthumb -mfpu=fpv4-sp-d16 -mfloat-abi=hard -O2 -ffunction-sections
          -fdata-sections -fno-exceptions -fno-rtti --specs=nano.specs -nostartfiles -Wl,--gc-sections
          -T${LINKER_DIR}/stm32f405xg.ld -L${LINKER_DIR})

execute_process(COMMAND "${CXX}" ${flags} "${SOURCE}" -o "${WORK}/no_heap.elf"
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "the image without malloc does not link, so the check below proves nothing:\n${err}")
endif()
message(STATUS "without malloc: links")

execute_process(COMMAND "${CXX}" ${flags} -DCOMANIP_USE_HEAP "${SOURCE}" -o "${WORK}/heap.elf"
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(rc EQUAL 0)
  message(FATAL_ERROR "an image that calls malloc linked: the heap guard does not hold")
endif()
if(NOT err MATCHES "the firmware must not allocate")
  message(FATAL_ERROR "the image that calls malloc failed to link, but not on the heap guard:\n${err}")
endif()
message(STATUS "with malloc: refused (\"the firmware must not allocate ...\")")
