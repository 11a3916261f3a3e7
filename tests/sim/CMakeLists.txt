# Tests of the simulator's own models (sim_host/), against physics.
comanip_test(test_serial_chain unit serial_chain_test.cpp)
