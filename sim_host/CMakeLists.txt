# The host "board" (docs/architecture.md): the plant the firmware's law closes its loop on, the lockstep rig,
# scenario files, the runner and the comanip-sim command.
include(${PROJECT_SOURCE_DIR}/cmake/program_version.cmake)
find_package(CLI11 CONFIG REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(fmt REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(Threads REQUIRED)

# The simulator's speed is a product requirement (≥ 100× real time, docs/simulation.md): its
# fixed-size Eigen code is built at -O3, where the small matrix products are inlined (-O2 leaves
# them out of line; the plant then runs ~1.7× slower). Not in Debug builds.
# The control period's path crosses libraries (runner → rig → plant, and the board application
# in firmware/), so these and the two programs that run scenarios are also link-time optimised
# (comanip_sim_lto, cmake/sim_lto.cmake).
function(comanip_sim_fast target)
  target_compile_options(${target} PRIVATE $<$<NOT:$<CONFIG:Debug>>:-O3>)
  comanip_sim_lto(${target})
endfunction()

# The simulator's plant: its own rigid-body dynamics, drives, sensors, organ and surgeon.
# Which layers each library uses is cmake/layers.json's (linked by cmake/layers.cmake); here the
# sources and the external libraries.
add_library(comanip_plant STATIC plant/rcm_plant.cpp plant/reference_plant.cpp)
comanip_warnings(comanip_plant)
comanip_sim_fast(comanip_plant)

# Scenario files (TOML) → Scenario.
add_library(comanip_scenario STATIC scenario/toml_fields.cpp scenario/scenario_file.cpp scenario/fault_events.cpp)
target_link_libraries(comanip_scenario PUBLIC tomlplusplus::tomlplusplus fmt::fmt)
comanip_warnings(comanip_scenario)

# Scenario → run in lockstep → CSV, summary, plots.
add_library(comanip_runner STATIC lockstep/board_rig.cpp runner/fault_injection.cpp runner/plant_setup.cpp runner/run_metrics.cpp runner/beta_change_metrics.cpp runner/signal_log.cpp
            runner/passivity_gate.cpp runner/scenario_run.cpp runner/summary_output.cpp runner/plots.cpp
            runner/sweep.cpp runner/freqresp.cpp)
target_link_libraries(comanip_runner PUBLIC nlohmann_json::nlohmann_json fmt::fmt Threads::Threads)
comanip_warnings(comanip_runner)
comanip_sim_fast(comanip_runner)

add_subdirectory(virtual_f405)
add_subdirectory(board_f405)

add_executable(comanip-sim app/comanip_sim.cpp)
target_link_libraries(comanip-sim PRIVATE comanip_runner comanip_sim_bus comanip_board_f405_sim CLI11::CLI11)
comanip_warnings(comanip-sim)
# `run --board f405` runs the board's code on the virtual STM32F405 (sim_host/board_f405): non-PIE,
# as comanip_board_f405_sim's interface says.
set_target_properties(comanip-sim PROPERTIES POSITION_INDEPENDENT_CODE OFF)
comanip_program_version(comanip-sim)
comanip_sim_lto(comanip-sim)

# The real-time factor benchmark (docs/simulation.md). Not a test: run it by hand.
find_package(benchmark QUIET)
if(benchmark_FOUND)
  add_executable(comanip-sim-bench bench/bench_real_time_factor.cpp)
  target_link_libraries(comanip-sim-bench PRIVATE comanip_runner benchmark::benchmark)
  target_compile_definitions(comanip-sim-bench PRIVATE COMANIP_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/scenarios")
  comanip_warnings(comanip-sim-bench)
  comanip_sim_lto(comanip-sim-bench)
endif()
add_subdirectory(bus)
