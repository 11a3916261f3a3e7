# comanip-can tests.
