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
set(stamp_text "flash ${flash}\nram ${ram}\n")

# ---- Worst-case stack depth (optional) -----------------------------------------------------------
# With -DCALLGRAPH_DIRS="<dir>;..." (object directories compiled with -fstack-usage
# -fcallgraph-info=su, which writes one .ci call graph per object) and/or -DCALLGRAPH_FILES=
# "<file.ci>;..." (a link-time optimised link with those flags writes the graph of the code it
# generates as <image>.ltrans<N>.ltrans.ci), -DSTACK_BUDGET=<bytes> and
# -DSTACK_CHAINS="name=root[+root...];...": the deepest call chain from each root, summed over the
# roots of a chain (a chain is what can be on the stack at once: the main loop's deepest point,
# plus an exception frame and the interrupt that preempts it), printed and checked against the
# budget. A function that calls something with no stack figure (a library function built without
# the flag, or an indirect call) counts STACK_UNKNOWN_BYTES (default 128) for it and is named in
# the report; recursion or a dynamic frame fails the check, since no bound follows.
#   -DEXCEPTION_FRAME=<bytes>: added per preempting root (default 104: the Cortex-M4F frame with
#   the FPU's registers, 26 words, plus alignment).
if(DEFINED CALLGRAPH_DIRS OR DEFINED CALLGRAPH_FILES)
  foreach(var STACK_BUDGET STACK_CHAINS)
    if(NOT DEFINED ${var})
      message(FATAL_ERROR "check_size.cmake: ${var} is not set (needed with CALLGRAPH_DIRS)")
    endif()
  endforeach()
  if(NOT DEFINED STACK_UNKNOWN_BYTES)
    set(STACK_UNKNOWN_BYTES 128)
  endif()
  if(NOT DEFINED EXCEPTION_FRAME)
    set(EXCEPTION_FRAME 104)
  endif()

  set(ci_files "")
  foreach(dir IN LISTS CALLGRAPH_DIRS)
    file(GLOB_RECURSE found "${dir}/*.ci")
    list(APPEND ci_files ${found})
  endforeach()
  foreach(ci IN LISTS CALLGRAPH_FILES)
    if(NOT EXISTS "${ci}")
      message(FATAL_ERROR "call graph ${ci} is missing (linked with -flto -fcallgraph-info=su?)")
    endif()
    list(APPEND ci_files "${ci}")
  endforeach()
  if(NOT ci_files)
    message(FATAL_ERROR "no .ci call graphs under ${CALLGRAPH_DIRS} (compiled with -fcallgraph-info=su?)")
  endif()

  # Nodes: id (a C identifier of the title) -> frame bytes; edges: id -> callee ids.
  # A node's title is its assembler name, prefixed with its file when GCC does not consider it
  # public: TU-local functions, but also template instances and inline functions (COMDAT). Those
  # are one function program-wide, so a C++ name other than an anonymous namespace's loses the
  # prefix, and a call from another file finds its frame.
  # A link-time optimised link's graph prefixes every title with its partition's object
  # (/tmp/ccXXXXXX.ltrans0.o:); one partition is the whole image, where LTO has already renamed
  # the TU-local functions apart (.lto_priv.N), so the prefix goes.
  macro(callgraph_id title out)
    set(_t "${title}")
    if(_t MATCHES "^[^:]*\\.ltrans[0-9]+\\.o:(.+)$")
      set(_t "${CMAKE_MATCH_1}")
    elseif(NOT _t MATCHES "_GLOBAL__N_")
      if(_t MATCHES "^.+:(_Z.*)$")
        set(_t "${CMAKE_MATCH_1}")
      endif()
    endif()
    string(MAKE_C_IDENTIFIER "${_t}" ${out})
  endmacro()
  foreach(ci IN LISTS ci_files)
    # One list element per line: the labels' C++ names hold semicolons, which a CMake list would
    # split on, and brackets, which would stop it from splitting.
    file(READ "${ci}" text)
    string(REPLACE ";" "," text "${text}")
    string(REPLACE "[" "(" text "${text}")
    string(REPLACE "]" ")" text "${text}")
    string(REPLACE "\n" ";" lines "${text}")
    foreach(line IN LISTS lines)
      if(line MATCHES "^node: { title: \"([^\"]+)\" label: \"([^\"]*)\"")
        set(label "${CMAKE_MATCH_2}")
        callgraph_id("${CMAKE_MATCH_1}" id)
        string(REGEX REPLACE "\\\\n.*" "" fn "${label}")
        if(label MATCHES "\\\\n([0-9]+) bytes \\(([a-z ,]+)\\)")
          set(frame_${id} ${CMAKE_MATCH_1})
          if(CMAKE_MATCH_2 MATCHES "dynamic" AND NOT CMAKE_MATCH_2 MATCHES "bounded")
            set(dynamic_${id} 1)
          endif()
          set(name_${id} "${fn}")
        elseif(NOT DEFINED name_${id})
          set(name_${id} "${fn}")
        endif()
      elseif(line MATCHES "^edge: { sourcename: \"([^\"]+)\" targetname: \"([^\"]+)\"")
        set(to_title "${CMAKE_MATCH_2}")
        callgraph_id("${CMAKE_MATCH_1}" from)
        callgraph_id("${to_title}" to)
        list(APPEND calls_${from} ${to})
      endif()
    endforeach()
  endforeach()

  # Depth of `id` (its frame plus its deepest callee) and its deepest path, memoised in global
  # properties (a CMake function's variables do not outlive it).
  function(stack_depth id)
    get_property(known GLOBAL PROPERTY depth_${id} SET)
    if(known)
      return()
    endif()
    get_property(visiting GLOBAL PROPERTY visiting_${id})
    if(visiting)
      set_property(GLOBAL APPEND PROPERTY stack_problems "recursion through ${name_${id}}")
      set_property(GLOBAL PROPERTY depth_${id} 0)
      set_property(GLOBAL PROPERTY path_${id} "(recursion)")
      return()
    endif()
    if(NOT DEFINED frame_${id})  # no figure: a library function or an indirect call
      set_property(GLOBAL PROPERTY depth_${id} ${STACK_UNKNOWN_BYTES})
      set_property(GLOBAL PROPERTY path_${id} "${name_${id}} (?)")
      set_property(GLOBAL APPEND PROPERTY unknown_callees "${name_${id}}")
      return()
    endif()
    if(dynamic_${id})
      set_property(GLOBAL APPEND PROPERTY stack_problems "unbounded dynamic frame in ${name_${id}}")
    endif()
    set_property(GLOBAL PROPERTY visiting_${id} 1)
    set(best 0)
    set(best_path "")
    set(callees ${calls_${id}})
    if(callees)
      list(REMOVE_DUPLICATES callees)
    endif()
    foreach(callee IN LISTS callees)
      stack_depth(${callee})
      get_property(d GLOBAL PROPERTY depth_${callee})
      if(d GREATER best)
        set(best ${d})
        get_property(p GLOBAL PROPERTY path_${callee})
        set(best_path " > ${p}")
      endif()
    endforeach()
    set_property(GLOBAL PROPERTY visiting_${id} "")
    math(EXPR total "${frame_${id}} + ${best}")
    set_property(GLOBAL PROPERTY depth_${id} ${total})
    set_property(GLOBAL PROPERTY path_${id} "${name_${id}} ${frame_${id}}${best_path}")
  endfunction()

  set(worst 0)
  set(report "")
  foreach(chain IN LISTS STACK_CHAINS)
    if(NOT chain MATCHES "^([^=]+)=(.+)$")
      message(FATAL_ERROR "STACK_CHAINS entry '${chain}' is not name=root[+root]")
    endif()
    set(chain_name "${CMAKE_MATCH_1}")
    string(REPLACE "+" ";" roots "${CMAKE_MATCH_2}")
    set(total 0)
    set(first 1)
    foreach(root IN LISTS roots)
      string(MAKE_C_IDENTIFIER "${root}" rid)
      if(NOT DEFINED frame_${rid})
        message(FATAL_ERROR "stack root ${root} not found in the call graphs")
      endif()
      stack_depth(${rid})
      get_property(d GLOBAL PROPERTY depth_${rid})
      get_property(p GLOBAL PROPERTY path_${rid})
      if(first)
        math(EXPR total "${total} + ${d}")
        set(first 0)
      else()
        math(EXPR total "${total} + ${EXCEPTION_FRAME} + ${d}")
      endif()
      string(APPEND report "\n    ${root}: ${d} B: ${p}")
    endforeach()
    string(APPEND report "\n  ${chain_name}: ${total} B")
    if(total GREATER worst)
      set(worst ${total})
    endif()
  endforeach()
  get_property(unknown_callees GLOBAL PROPERTY unknown_callees)
  get_property(stack_problems GLOBAL PROPERTY stack_problems)
  if(unknown_callees)
    list(REMOVE_DUPLICATES unknown_callees)
    list(JOIN unknown_callees ", " unknown_list)
    string(APPEND report "\n  counted at ${STACK_UNKNOWN_BYTES} B each (no stack figure): ${unknown_list}")
  endif()
  message(STATUS "${name}: worst-case stack ${worst} B of ${STACK_BUDGET} B budget (per chain, "
                 "deepest path, frame sizes in B):${report}")
  if(stack_problems)
    list(JOIN stack_problems "\n  " problem_list)
    message(FATAL_ERROR "${name}: no stack bound:\n  ${problem_list}")
  endif()
  if(worst GREATER STACK_BUDGET)
    message(FATAL_ERROR "${name}: worst-case stack ${worst} B exceeds the budget of ${STACK_BUDGET} B")
  endif()
  string(APPEND stamp_text "stack ${worst}\n")
endif()

if(DEFINED STAMP)
  file(WRITE "${STAMP}" "${stamp_text}")
endif()
