# The host-side CAN transports (docs/can-transports.md), one library for the tool and the
# simulator: SocketCAN, the socketcand client, and the socketcand server the simulated bus is
# reached through, with the socketcand protocol they share.
add_library(comanip_can_transport STATIC
  posix_fd.cpp
  socketcan_transport.cpp
  socketcand_protocol.cpp
  socketcand_transport.cpp
  socketcand_server.cpp)
comanip_warnings(comanip_can_transport)
