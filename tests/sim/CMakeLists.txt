# Tests of the simulator's own models (sim_host/), against physics.
comanip_test(test_serial_chain unit serial_chain_test.cpp)
comanip_test(test_rcm_plant unit rcm_plant_test.cpp)
target_link_libraries(test_rcm_plant PRIVATE comanip_plant)
comanip_test(test_scenario_file unit scenario_file_test.cpp)
target_link_libraries(test_scenario_file PRIVATE comanip_runner)
target_compile_definitions(test_scenario_file PRIVATE COMANIP_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/scenarios")
comanip_test(test_signal_analysis unit signal_analysis_test.cpp)
