# tests of firmware/law
