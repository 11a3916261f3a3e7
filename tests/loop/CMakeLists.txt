# Closed-loop tests: the law against a plant, in simulated time (never the wall clock).
comanip_test(test_plant_equilibrium loop plant_equilibrium_test.cpp)
target_link_libraries(test_plant_equilibrium PRIVATE comanip_plant)
# The shipped scenarios through the runner (scenarios/*.toml).
comanip_test(test_scenario_loop loop scenario_loop_test.cpp)
target_link_libraries(test_scenario_loop PRIVATE comanip_runner)
target_compile_definitions(test_scenario_loop PRIVATE COMANIP_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/scenarios")
# The board tuned over CAN: a simulated board (application + CAN node) driven by host frames.
comanip_test(test_can_bus_loop loop can_bus_loop_test.cpp)
target_link_libraries(test_can_bus_loop PRIVATE comanip_sim_bus)
target_compile_definitions(test_can_bus_loop PRIVATE COMANIP_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/scenarios")
