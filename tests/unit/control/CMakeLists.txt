# tests of firmware/control
comanip_test(test_low_pass unit low_pass_test.cpp)
comanip_test(test_joint_channel unit joint_channel_test.cpp)
comanip_test(test_motor_model unit motor_model_test.cpp)
comanip_test(test_organ_force_ceiling unit organ_force_ceiling_test.cpp)
