# The host-side CAN transports (owner: transport work). Library: comanip_can_transport.
