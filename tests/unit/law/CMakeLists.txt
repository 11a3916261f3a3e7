comanip_test(test_law_params unit law_params_test.cpp)
comanip_test(test_comanip_law unit comanip_law_test.cpp)
target_link_libraries(test_comanip_law PRIVATE comanip_plant)
comanip_test(test_beta_ramp unit beta_ramp_test.cpp)
