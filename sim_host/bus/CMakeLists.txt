# The simulated CAN bus (DESIGN.md §3, §6; docs/can-transports.md).

# The socketcand server on TCP that the simulated board's bus is reached through.
add_library(comanip_sim_bus_server STATIC socketcand_server.cpp)
target_link_libraries(comanip_sim_bus_server PUBLIC comanip_can_transport)
comanip_warnings(comanip_sim_bus_server)
