# The CAN protocol's codec (firmware/can/): frames and packing, every message against hand-packed
# bytes and round trips, the parameter table derived from the law's GainSpec walk, the bus load.
# The DBC's agreement with the codec is tested in host_tools/can/.
comanip_test(test_can_frame unit can_frame_test.cpp)
comanip_test(test_can_messages unit can_messages_test.cpp)
comanip_test(test_can_params unit can_params_test.cpp)
comanip_test(test_can_transfer unit can_transfer_test.cpp)
comanip_test(test_law_config_fields unit law_config_fields_test.cpp)
comanip_test(test_config_blob unit config_blob_test.cpp)
comanip_test(test_can_message_specs unit can_message_specs_test.cpp)
