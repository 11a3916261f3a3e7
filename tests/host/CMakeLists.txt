# Host-side tools tests: the CAN transports and the comanip-can tool (label unit).
add_subdirectory(can_transport)
add_subdirectory(can_tool)
