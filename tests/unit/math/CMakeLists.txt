comanip_test(test_fixed_point unit fixed_point_test.cpp)
