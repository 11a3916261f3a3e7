comanip_test(test_law_params unit law_params_test.cpp)
comanip_test(test_beta_ramp unit beta_ramp_test.cpp)
