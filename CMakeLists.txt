cmake_minimum_required(VERSION 3.25)
project(comanip VERSION 0.1.0 DESCRIPTION "Augmented comanipulation firmware and tools"
        LANGUAGES C CXX ASM)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

include(cmake/warnings.cmake)
include(cmake/sim_lto.cmake)
include(cmake/layers.cmake)

# The sanitizers are the preset sanitize's flags (CMakePresets.json: clang-14, ASan + UBSan and
# libFuzzer's edge coverage on every source), which also turns on the harnesses.
option(COMANIP_FUZZ "Host build of the libFuzzer harnesses of tests/fuzz (clang only: the preset sanitize)" OFF)

# Eigen 3.4, fixed-size only: any heap allocation inside Eigen is a bug (EIGEN_NO_MALLOC).
find_package(Eigen3 3.4 REQUIRED NO_MODULE)

# firmware/ is built for every target: the same control code on the board and in the simulator.
add_subdirectory(firmware)
add_subdirectory(drivers)

if(CMAKE_CROSSCOMPILING)
  add_subdirectory(board)
else()
  enable_testing()
  add_subdirectory(sim_host)
  add_subdirectory(host_tools)
  add_subdirectory(tests)
  if(COMANIP_FUZZ)
    add_subdirectory(tests/fuzz)
  endif()
endif()

# The layers' targets linked as cmake/layers.json says (docs/architecture.md).
comanip_link_layers()
