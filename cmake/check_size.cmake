# Post-build check of a firmware image against its memory budget (cmake -P script).
#
#   cmake -DELF=<image.elf> -DSIZE_TOOL=arm-none-eabi-size -DFLASH_BUDGET=<bytes>
#         -DRAM_BUDGET=<bytes> [-DRESERVED_SECTIONS=".stack;.stack_guard"] [-DBIN=<image.bin>]
#         [-DBIN_LIMIT=<bytes>] [-DSTAMP=<file>] -P check_size.cmake
#
# flash = text + data of `size -B` (code, constants, vector table, unwind and init tables, and the
#         initial images of .data and .control_state);
# RAM   = data + bss of `size -B`, minus the sections in RESERVED_SECTIONS (the stack and its
#         guard: a reservation, not use), sizes from `size -A`. .noinit counts as RAM.
# The .bin, if given, must not exceed BIN_LIMIT (default: FLASH_BUDGET): a section loaded at a
# RAM address by mistake shows there as a .bin hundreds of MB long.
# On success STAMP is written, so that the build reruns the check until it passes.
cmake_minimum_required(VERSION 3.25)

foreach(var ELF SIZE_TOOL FLASH_BUDGET RAM_BUDGET)
  if(NOT DEFINED ${var})
    message(FATAL_ERROR "check_size.cmake: ${var} is not set")
  endif()
endforeach()
if(NOT DEFINED RESERVED_SECTIONS)
  set(RESERVED_SECTIONS ".stack;.stack_guard")
endif()
if(NOT DEFINED BIN_LIMIT)
  set(BIN_LIMIT ${FLASH_BUDGET})
endif()
if(DEFINED STAMP)
  file(REMOVE "${STAMP}")
endif()

execute_process(COMMAND "${SIZE_TOOL}" -B -d "${ELF}"
                OUTPUT_VARIABLE berkeley RESULT_VARIABLE rc ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "${SIZE_TOOL} -B failed: ${err}")
endif()
execute_process(COMMAND "${SIZE_TOOL}" -A -d "${ELF}"
                OUTPUT_VARIABLE sysv RESULT_VARIABLE rc ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "${SIZE_TOOL} -A failed: ${err}")
endif()
message(STATUS "${berkeley}")

# Berkeley: a header line, then "text data bss dec hex filename".
string(REGEX MATCH "\n[ \t]*([0-9]+)[ \t]+([0-9]+)[ \t]+([0-9]+)[ \t]+" row "${berkeley}")
if(NOT row)
  message(FATAL_ERROR "cannot read the output of ${SIZE_TOOL} -B:\n${berkeley}")
endif()
set(text ${CMAKE_MATCH_1})
set(data ${CMAKE_MATCH_2})
set(bss ${CMAKE_MATCH_3})

# SysV: "name size addr" per section.
set(reserved 0)
string(REPLACE "\n" ";" lines "${sysv}")
foreach(line IN LISTS lines)
  if(line MATCHES "^([^ \t]+)[ \t]+([0-9]+)[ \t]+([0-9]+)")
    if(CMAKE_MATCH_1 IN_LIST RESERVED_SECTIONS)
      math(EXPR reserved "${reserved} + ${CMAKE_MATCH_2}")
    endif()
  endif()
endforeach()

math(EXPR flash "${text} + ${data}")
math(EXPR ram "${data} + ${bss} - ${reserved}")
math(EXPR flash_pm "${flash} * 1000 / ${FLASH_BUDGET}")
math(EXPR ram_pm "${ram} * 1000 / ${RAM_BUDGET}")
macro(permille out value)
  math(EXPR _int "${value} / 10")
  math(EXPR _frac "${value} % 10")
  set(${out} "${_int}.${_frac}")
endmacro()
permille(flash_pct ${flash_pm})
permille(ram_pct ${ram_pm})
get_filename_component(name "${ELF}" NAME)
message(STATUS "${name}: flash ${flash} B of ${FLASH_BUDGET} B budget (${flash_pct} %), "
               "RAM ${ram} B of ${RAM_BUDGET} B budget (${ram_pct} %), "
               "stack reservation ${reserved} B not counted")

set(failed "")
if(flash GREATER FLASH_BUDGET)
  string(APPEND failed "\n  flash (text + data) ${flash} B exceeds the budget of ${FLASH_BUDGET} B")
endif()
if(ram GREATER RAM_BUDGET)
  string(APPEND failed "\n  RAM (data + bss without the stack) ${ram} B exceeds the budget of ${RAM_BUDGET} B")
endif()
if(DEFINED BIN)
  file(SIZE "${BIN}" bin_size)
  if(bin_size GREATER BIN_LIMIT)
    string(APPEND failed "\n  ${BIN} is ${bin_size} B, more than ${BIN_LIMIT} B: a section with a RAM load address?")
  endif()
endif()
if(failed)
  message(FATAL_ERROR "${name} is over its memory budget:${failed}\n(see the .map next to it)")
endif()
if(DEFINED STAMP)
  file(WRITE "${STAMP}" "flash ${flash}\nram ${ram}\n")
endif()
