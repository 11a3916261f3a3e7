# comanip-can, the host tuning tool (docs/can-tool.md): the library comanip_can_client (board
# client, parameters by name, telemetry assembly, candump decoding, the configuration file and its
# transfer, the commands) and the executable. Tests: tests/host/can_tool.
include(${PROJECT_SOURCE_DIR}/cmake/program_version.cmake)
find_package(CLI11 CONFIG REQUIRED)
find_package(fmt REQUIRED)
find_package(tomlplusplus REQUIRED)

add_library(comanip_can_client STATIC
  board_client.cpp
  candump_log.cpp
  commands.cpp
  config_file.cpp
  config_transfer.cpp
  duration.cpp
  frame_text.cpp
  monitor_view.cpp
  param_names.cpp
  plot.cpp
  telemetry_assembler.cpp
  telemetry_csv.cpp
)
target_link_libraries(comanip_can_client PUBLIC fmt::fmt PRIVATE tomlplusplus::tomlplusplus)
comanip_warnings(comanip_can_client)

add_executable(comanip-can main.cpp)
target_link_libraries(comanip-can PRIVATE comanip_can_client CLI11::CLI11)
# The transports are another engineer's work in progress: the tool builds without them (and
# then says so when asked to open a bus).
if(TARGET comanip_can_transport)
  target_link_libraries(comanip-can PRIVATE comanip_can_transport)
  target_compile_definitions(comanip-can PRIVATE COMANIP_HAVE_CAN_TRANSPORT=1)
endif()
comanip_warnings(comanip-can)
comanip_program_version(comanip-can)
