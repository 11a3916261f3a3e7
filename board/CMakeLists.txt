# Boards (DESIGN.md §3): one folder per board, built only when cross-compiling. A board folder
# holds startup, vector table, clocks, pin map and which driver serves what, and links the
# firmware image.
add_subdirectory(joint_ctrl_f405)
# The emulated variant for QEMU's netduinoplus2, and the unit-test images that run on it
# (tests/target; the host tree runs them in QEMU under the ctest label `target`).
add_subdirectory(qemu_netduinoplus2)
add_subdirectory(${PROJECT_SOURCE_DIR}/tests/target ${CMAKE_BINARY_DIR}/tests/target)
