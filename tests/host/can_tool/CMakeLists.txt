# comanip-can tests (label unit): the board client against a scripted fake board on an in-memory
# bus with a simulated clock (fake_board.*), parameters by name, durations, telemetry loss
# counting, candump decoding, the configuration transfer. Expected numbers are worked out by hand
# from docs/can-protocol.md, not taken from the code under test.
comanip_test(can_tool_tests unit
  fake_board.cpp
  test_board_client.cpp
  test_commands.cpp
  test_config_transfer.cpp
  test_decode.cpp
  test_names_and_durations.cpp
  test_telemetry.cpp
)
target_link_libraries(can_tool_tests PRIVATE comanip_can_client)
target_compile_definitions(can_tool_tests PRIVATE CAN_TOOL_TESTDATA="${CMAKE_CURRENT_SOURCE_DIR}/testdata")
