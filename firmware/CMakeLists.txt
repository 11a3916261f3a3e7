# The control code: the same sources on the board and in the host simulator. It knows no
# registers; hardware reaches it through the raw sample of law/law_io.hpp.
add_library(comanip_firmware STATIC
  law/rcm_law.cpp
  law/rcm_law_config.cpp
  law/rcm_law_fixed.cpp
  app/joint_controller.cpp
  app/joint_controller_main_loop.cpp
  app/persistent_faults.cpp
  app/can_node.cpp
)
target_include_directories(comanip_firmware PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(comanip_firmware PUBLIC Eigen3::Eigen)
# Any heap allocation inside Eigen aborts; no Eigen assertion code on the board.
target_compile_definitions(comanip_firmware PUBLIC EIGEN_NO_MALLOC $<$<BOOL:${CMAKE_CROSSCOMPILING}>:EIGEN_NO_DEBUG>)
comanip_warnings(comanip_firmware)
if(CMAKE_CROSSCOMPILING)
  # Control code at -O2 whatever the build type (DESIGN.md §6).
  target_compile_options(comanip_firmware PRIVATE -O2)
else()
  # On the host the simulator steps the application and the law 10,000 times a simulated second;
  # link-time optimisation lets the application's step inline the law's (rcm_law.cpp) and the
  # simulator's rig inline both (cmake/sim_lto.cmake). Flags only: the same code.
  comanip_sim_lto(comanip_firmware)
endif()
