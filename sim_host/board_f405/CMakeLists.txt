# The board's own code on the virtual STM32F405 with the simulator's plant in the loop
# (docs/virtual-board.md, "The plant in the loop"): board_io.cpp, can_link.cpp and fault_latch.cpp
# compiled for the host against the drivers' and the core's host backends, F405Rig, and the
# scenario runner's rig `--board f405`. Whatever links it links without PIE (the DMA model writes
# the board's buffers at the 32-bit addresses the board gives it, M0AR, which only a non-PIE
# image's data has) and with JointController::step wrapped (the link seam F405Rig observes the
# board's outputs through, f405_rig.hpp).
add_library(comanip_board_f405_sim STATIC
  f405_faults.cpp
  f405_rig.cpp
  f405_scenario_rig.cpp
  ${PROJECT_SOURCE_DIR}/board/joint_ctrl_f405/board_io.cpp
  ${PROJECT_SOURCE_DIR}/board/joint_ctrl_f405/can_link.cpp
  ${PROJECT_SOURCE_DIR}/board/stm32f405/fault_latch.cpp
)
# The layers it uses are linked from cmake/layers.json (cmake/layers.cmake).
target_link_libraries(comanip_board_f405_sim PUBLIC fmt::fmt)
comanip_warnings(comanip_board_f405_sim)
set_target_properties(comanip_board_f405_sim PROPERTIES POSITION_INDEPENDENT_CODE OFF)
target_link_options(comanip_board_f405_sim INTERFACE -no-pie
  -Wl,--wrap=_ZN7comanip3app15JointController4stepERKNS_3law9RawSampleILi4EEERKNS0_11BoardInputsE)
