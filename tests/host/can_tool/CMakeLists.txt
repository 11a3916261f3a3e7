# comanip-can tests (label unit): the board client against a scripted fake board on an in-memory
# bus with a simulated clock (fake_board.*), parameters by name, durations, telemetry loss
# counting, candump decoding, the configuration transfer. Expected numbers are worked out by hand
# from docs/can-protocol.md, not taken from the code under test.
comanip_test(can_tool_tests unit
  fake_board.cpp
  test_board_client.cpp
  test_commands.cpp
  test_config_file.cpp
  test_config_transfer.cpp
  test_decode.cpp
  test_docs.cpp
  test_joint_numbering.cpp
  test_names_and_durations.cpp
  test_telemetry.cpp
)
target_link_libraries(can_tool_tests PRIVATE comanip_can_client comanip_can_dbc_spec)
target_compile_definitions(can_tool_tests PRIVATE CAN_TOOL_TESTDATA="${CMAKE_CURRENT_SOURCE_DIR}/testdata"
                                                  CAN_TOOL_DOC="${PROJECT_SOURCE_DIR}/docs/can-tool.md")

# The executable's exit codes for what needs no board (usage, files) and for a bus that cannot be
# opened (no AF_CAN here; nothing listens on port 1).
function(can_tool_cli name expect regex)
  add_test(NAME can_tool_cli_${name}
           COMMAND ${CMAKE_COMMAND} -DCMD=$<TARGET_FILE:comanip-can> "-DARGS=${ARGN}" -DEXPECT=${expect}
                   "-DREGEX=${regex}" -P ${PROJECT_SOURCE_DIR}/cmake/check_exit.cmake)
  set_tests_properties(can_tool_cli_${name} PROPERTIES LABELS unit)
endfunction()
can_tool_cli(help 0 "Exit codes:.*2  usage.*10  the board went silent" --help)
can_tool_cli(unknown_param 2 "kp is per joint, write kp\\[1\\] \\.\\. kp\\[4\\]" get kp)
can_tool_cli(not_a_number 2 "'abc' is not a finite number" set beta=abc)
can_tool_cli(bad_duration 2 "no unit" ramp beta 0.5 --over 2)
can_tool_cli(bad_node 2 "" --node 40 status)
can_tool_cli(no_subcommand 2 "")
can_tool_cli(decode_malformed 2 "bench.log:23:" decode ${CMAKE_CURRENT_SOURCE_DIR}/testdata/bench.log)
can_tool_cli(decode_missing 9 "cannot read" decode ${CMAKE_CURRENT_BINARY_DIR}/no-such.log)
can_tool_cli(no_bus 3 "" --socketcand 127.0.0.1:1 status)
can_tool_cli(config_template 0 "\\[\\[motors\\]\\]  # motors\\[3\\]: joint 4, insertion" config-template)
can_tool_cli(load_config_check_missing 9 "cannot read" load-config --check ${CMAKE_CURRENT_BINARY_DIR}/no-such.toml)
