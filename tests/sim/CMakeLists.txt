# Tests of the simulator's own models (sim_host/), against physics.
comanip_test(test_serial_chain unit serial_chain_test.cpp)
comanip_test(test_rcm_plant unit rcm_plant_test.cpp)
target_link_libraries(test_rcm_plant PRIVATE comanip_plant)
