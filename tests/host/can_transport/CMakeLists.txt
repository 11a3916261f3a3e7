# The host's CAN transports and the simulated bus's socketcand server (label unit):
# docs/can-transports.md says what each test covers.
comanip_test(socketcand_protocol_test unit socketcand_protocol_test.cpp)
target_link_libraries(socketcand_protocol_test PRIVATE comanip_can_transport)
comanip_test(socketcan_transport_test unit socketcan_transport_test.cpp)
target_link_libraries(socketcan_transport_test PRIVATE comanip_can_transport)
comanip_test(socketcand_loopback_test unit socketcand_loopback_test.cpp)
target_link_libraries(socketcand_loopback_test PRIVATE comanip_can_transport comanip_sim_bus_server Threads::Threads)
