# Protocol tests: comanip-can and independent clients against the simulated board (label protocol).
