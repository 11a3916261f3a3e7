# Closed-loop tests: the law against a plant, in simulated time (never the wall clock).
comanip_test(test_loop_equilibrium loop equilibrium_test.cpp)
target_link_libraries(test_loop_equilibrium PRIVATE comanip_minimal_plant)
comanip_test(test_plant_equilibrium loop plant_equilibrium_test.cpp)
target_link_libraries(test_plant_equilibrium PRIVATE comanip_plant)
