# The host "board": for now the minimal plant the law's first loop tests and the core demo close
# their loop on. The full plant, scenarios and the comanip-sim command come with the Host
# simulation issue.
# The plant of the Host-simulation issue: its own rigid-body dynamics, drives, sensors, organ and
# surgeon.
add_library(comanip_plant STATIC plant/rcm_plant.cpp plant/reference_plant.cpp)
target_link_libraries(comanip_plant PUBLIC comanip_firmware)
comanip_warnings(comanip_plant)

add_library(comanip_minimal_plant STATIC minimal_plant/minimal_plant.cpp minimal_plant/loop_rig.cpp)
target_link_libraries(comanip_minimal_plant PUBLIC comanip_firmware)
comanip_warnings(comanip_minimal_plant)

find_package(CLI11 CONFIG REQUIRED)
add_executable(comanip-core-demo core_demo/core_demo.cpp)
target_link_libraries(comanip-core-demo PRIVATE comanip_minimal_plant CLI11::CLI11)
comanip_warnings(comanip-core-demo)
