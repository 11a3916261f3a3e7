# The host's CAN transports and the simulated bus's socketcand server (label unit):
# docs/can-transports.md says what each test covers.
comanip_test(socketcand_protocol_test unit socketcand_protocol_test.cpp)
target_link_libraries(socketcand_protocol_test PRIVATE comanip_can_transport)
comanip_test(socketcan_transport_test unit socketcan_transport_test.cpp)
target_link_libraries(socketcan_transport_test PRIVATE comanip_can_transport)
comanip_test(socketcand_loopback_test unit socketcand_loopback_test.cpp)
target_link_libraries(socketcand_loopback_test PRIVATE comanip_can_transport Threads::Threads)

# python-can's socketcand client (Debian's python3-can for /usr/bin/python3) against the server;
# skipped (77), with the reason, where python3-can is missing.
add_executable(python_can_interop python_can_interop.cpp)
target_link_libraries(python_can_interop PRIVATE comanip_can_transport)
comanip_warnings(python_can_interop)
add_test(NAME socketcand_python_can_interop
         COMMAND python_can_interop ${COMANIP_DEBIAN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/python_can_client.py)
set_tests_properties(socketcand_python_can_interop PROPERTIES LABELS unit SKIP_RETURN_CODE 77 TIMEOUT 120)
