# tests of firmware/arm
comanip_test(test_arm_kinematics unit kinematics_test.cpp)
comanip_test(test_arm_dynamics unit dynamics_test.cpp)
comanip_test(test_arm_float_build unit float_build_test.cpp)
comanip_test(test_arm_inertia_structure unit inertia_structure_test.cpp)
comanip_test(test_arm_step_forms unit step_forms_test.cpp)
