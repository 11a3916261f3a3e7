# Boards (docs/architecture.md): one folder per board, built only when cross-compiling. A board
# folder holds clocks, pin map and which driver serves what, and links the firmware image;
# stm32f405/ holds what both STM32F405 boards share (startup and vector table, the Cortex-M4 core
# registers, the latched fault record, the control state's placement).
add_library(comanip_board_stm32f405 INTERFACE)  # headers; each image compiles the sources it needs
add_subdirectory(joint_ctrl_f405)
# The emulated variant for QEMU's netduinoplus2, and the unit-test images that run on it
# (tests/target; the host tree runs them in QEMU under the ctest label `target`).
add_subdirectory(qemu_netduinoplus2)
add_subdirectory(${PROJECT_SOURCE_DIR}/tests/target ${CMAKE_BINARY_DIR}/tests/target)
