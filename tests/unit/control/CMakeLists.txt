# tests of firmware/control
