# The simulated CAN bus: the socketcand server on loopback and the board endpoints.
