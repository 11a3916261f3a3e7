# The control code: the same sources on the board and in the host simulator. It knows no
# registers; hardware reaches it through the raw sample of law/law_io.hpp.
#
# One target per layer (folder). Which layer uses which is cmake/layers.json's, and
# cmake/layers.cmake links them from it (docs/architecture.md); here only the sources and the
# external libraries. The header-only layers are INTERFACE targets: their code is compiled into
# whatever includes it, with that target's flags.
add_library(comanip_math INTERFACE)
# Any heap allocation inside Eigen aborts; no Eigen assertion code on the board. Every layer that
# uses Eigen reaches it through math.
target_link_libraries(comanip_math INTERFACE Eigen3::Eigen)
target_compile_definitions(comanip_math INTERFACE EIGEN_NO_MALLOC $<$<BOOL:${CMAKE_CROSSCOMPILING}>:EIGEN_NO_DEBUG>)

add_library(comanip_arm INTERFACE)        # the arm model the controller uses (RCM kinematics, dynamics)
add_library(comanip_sensing INTERFACE)    # F/T sensor chains, T12, the tare
add_library(comanip_control INTERFACE)    # the per-joint blocks: G(s), C_tau, motor model
add_library(comanip_encoders INTERFACE)   # encoder counts to q, q-dot
add_library(comanip_passivity INTERFACE)  # the passivity gate's analysis
add_library(comanip_can_codec INTERFACE)  # the CAN protocol's frames and parameter table

# The law: its step (the control interrupt's), its configuration side, the fixed-point build.
add_library(comanip_law STATIC
  law/rcm_law.cpp
  law/rcm_law_config.cpp
  law/rcm_law_fixed.cpp
)
# The application: the joint controller's interrupt path and main-loop side, the fault record,
# the CAN node.
add_library(comanip_app STATIC
  app/joint_controller.cpp
  app/joint_controller_main_loop.cpp
  app/persistent_faults.cpp
  app/can_node.cpp
)

# Every layer of firmware/, for the tests, which may use all of them (cmake/layers.json).
add_library(comanip_firmware INTERFACE)
target_link_libraries(comanip_firmware INTERFACE comanip_math comanip_arm comanip_sensing comanip_control
                      comanip_encoders comanip_law comanip_passivity comanip_can_codec comanip_app)

foreach(t comanip_law comanip_app)
  comanip_warnings(${t})
  if(CMAKE_CROSSCOMPILING)
    # Control code at -O2 whatever the build type: at -Os Eigen's fixed-size loops stay out of
    # line (docs/target-benchmarks.md).
    target_compile_options(${t} PRIVATE -O2)
  else()
    # On the host the simulator steps the application and the law 10,000 times a simulated
    # second; link-time optimisation lets the application's step inline the law's (rcm_law.cpp)
    # and the simulator's rig inline both (cmake/sim_lto.cmake). Flags only: the same code.
    comanip_sim_lto(${t})
  endif()
endforeach()
