# The simulated CAN bus (docs/simulation.md, docs/can-transports.md). It is reached through the
# host transports' socketcand server (host_tools/can/transport, the library the tool uses too).

# The simulated boards on the bus: the application and its CAN node on the plant (SimBoard), and
# the lockstep loop serving them (run_bus, `comanip-sim serve`).
set(sim_build_id_header ${CMAKE_CURRENT_BINARY_DIR}/generated/comanip_build_id.h)
add_custom_target(comanip_sim_build_id
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DOUT=${sim_build_id_header}
          -DVERSION=${PROJECT_VERSION} -P ${PROJECT_SOURCE_DIR}/cmake/build_id.cmake
  BYPRODUCTS ${sim_build_id_header}
  COMMENT "comanip-sim: build id"
  VERBATIM)
add_library(comanip_sim_bus STATIC sim_board.cpp bus_simulation.cpp)
target_include_directories(comanip_sim_bus PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
add_dependencies(comanip_sim_bus comanip_sim_build_id)
comanip_warnings(comanip_sim_bus)
comanip_sim_fast(comanip_sim_bus)
