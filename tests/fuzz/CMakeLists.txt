# libFuzzer harnesses (docs/fuzzing.md): one executable per target, each built with ASan and UBSan
# (the sanitize preset compiles everything with -fsanitize=address,undefined,
# -fno-sanitize-recover=undefined and libFuzzer's edge coverage, -fsanitize-coverage=
# inline-8bit-counters,pc-table; the harnesses link libFuzzer's main with -fsanitize=fuzzer).
# Each has a ctest (label fuzz) that runs a bounded smoke on its seed corpus, corpus/<target>/,
# and one that replays the saved reproducers of crashes/<target>/ (regression tests).
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "COMANIP_FUZZ needs clang (libFuzzer): configure with `cmake --preset sanitize`")
endif()

set(COMANIP_FUZZ_SMOKE_SECONDS 25 CACHE STRING "seconds of each fuzz target's smoke run in ctest")

add_custom_target(comanip_fuzz)
set(smoke ${CMAKE_CURRENT_SOURCE_DIR}/smoke.sh)

# comanip_fuzz_target(NAME SOURCE LIBRARIES...): fuzz_NAME, its smoke and its replay test.
function(comanip_fuzz_target name source)
  add_executable(fuzz_${name} ${source})
  target_link_libraries(fuzz_${name} PRIVATE ${ARGN})
  target_include_directories(fuzz_${name} PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  # The project's warning set, as errors for the harnesses alone: COMANIP_WERROR is GCC's policy
  # (CI's host build); clang-14 reports more in code this build does not own (-Wpedantic on the
  # law's explicit instantiations), so the sanitize preset leaves it off.
  comanip_warnings(fuzz_${name})
  target_compile_options(fuzz_${name} PRIVATE -Werror)
  add_dependencies(comanip_fuzz fuzz_${name})
  add_test(NAME fuzz_${name}_smoke
           COMMAND bash ${smoke} smoke $<TARGET_FILE:fuzz_${name}> ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name}
                   ${CMAKE_CURRENT_BINARY_DIR}/work/${name} ${COMANIP_FUZZ_SMOKE_SECONDS})
  add_test(NAME fuzz_${name}_replay
           COMMAND bash ${smoke} replay $<TARGET_FILE:fuzz_${name}> ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name}
                   ${CMAKE_CURRENT_SOURCE_DIR}/crashes/${name})
  set_tests_properties(fuzz_${name}_smoke fuzz_${name}_replay PROPERTIES LABELS fuzz)
endfunction()

comanip_fuzz_target(can_node fuzz_can_node.cpp comanip_app comanip_law comanip_passivity comanip_can_codec)
comanip_fuzz_target(can_codec fuzz_can_codec.cpp comanip_can_codec comanip_law)
comanip_fuzz_target(socketcand fuzz_socketcand.cpp comanip_can_transport)
comanip_fuzz_target(scenario_file fuzz_scenario_file.cpp comanip_scenario)
comanip_fuzz_target(gains_file fuzz_gains_file.cpp comanip_gains_file)
comanip_fuzz_target(config_file fuzz_config_file.cpp comanip_can_client comanip_can_codec comanip_law)
comanip_fuzz_target(param_store fuzz_param_store.cpp comanip_app comanip_can_codec)

# The seed generator of make_corpus.sh (not a harness; not built by the build preset fuzz).
add_executable(fuzz_make_corpus EXCLUDE_FROM_ALL make_corpus.cpp)
target_link_libraries(fuzz_make_corpus PRIVATE comanip_app comanip_law comanip_can_codec comanip_can_client)
target_include_directories(fuzz_make_corpus PRIVATE ${PROJECT_SOURCE_DIR})
comanip_warnings(fuzz_make_corpus)
target_compile_options(fuzz_make_corpus PRIVATE -Werror)
