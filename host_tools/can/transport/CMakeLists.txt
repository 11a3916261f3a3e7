# The host-side CAN transports (DESIGN.md §3, §6; docs/can-transports.md): SocketCAN and the
# socketcand client, the socketcand protocol they and the simulated bus's server share.
add_library(comanip_can_transport STATIC
  posix_fd.cpp
  socketcan_transport.cpp
  socketcand_protocol.cpp
  socketcand_transport.cpp)
target_link_libraries(comanip_can_transport PUBLIC comanip_firmware)
comanip_warnings(comanip_can_transport)
