# Host tests, through GoogleTest and ctest. Labels: unit (one block against independent numbers),
# loop (the law closing a loop on a plant, in simulated time), target (the cross-built images of
# build/stm32f405 run under QEMU: build that preset first; scripts/build.sh does).
#
# The law's unit tests use only TEST and the EXPECT_/ASSERT_ comparison macros (no fixtures, no
# gmock, no death tests), so that the same sources can also run on the emulated Cortex-M4F through
# a small semihosted runner providing those macros (DESIGN.md §6).
find_package(GTest REQUIRED)

function(comanip_test name label)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE comanip_firmware comanip_test_support GTest::gtest_main)
  comanip_warnings(${name})
  add_test(NAME ${name} COMMAND ${name} --gtest_brief=1)
  set_tests_properties(${name} PROPERTIES LABELS ${label})
endfunction()

add_library(comanip_test_support INTERFACE)
target_include_directories(comanip_test_support INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})

add_subdirectory(unit)
add_subdirectory(loop)
add_subdirectory(target)
add_subdirectory(sim)
add_subdirectory(host)
add_subdirectory(protocol)
