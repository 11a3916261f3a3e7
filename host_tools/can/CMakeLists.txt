# The CAN protocol's host side: comanip-can-dbc, which generates the DBC and the docs' parameter
# table from the codec (firmware/can/), and the tests that keep the committed copies in sync with
# it; the transports (transport/) and the comanip-can tool (tool/).
include(${PROJECT_SOURCE_DIR}/cmake/program_version.cmake)
add_library(comanip_can_dbc_spec STATIC dbc_spec.cpp)
comanip_warnings(comanip_can_dbc_spec)

add_executable(comanip-can-dbc comanip_can_dbc.cpp)
target_link_libraries(comanip-can-dbc PRIVATE comanip_can_dbc_spec CLI11::CLI11)
comanip_warnings(comanip-can-dbc)
comanip_program_version(comanip-can-dbc)

# Debian's python3, the one python3-canmatrix is installed for (a python3 earlier on PATH may not
# see it).
set(COMANIP_DEBIAN_PYTHON /usr/bin/python3 CACHE FILEPATH "python3 with python3-canmatrix (Debian)")
set(in_sync ${CMAKE_CURRENT_SOURCE_DIR}/check_generated.cmake)

# 1. The committed DBC is what the codec's description generates, byte for byte.
add_test(NAME can_dbc_in_sync
         COMMAND ${CMAKE_COMMAND} -DGEN=$<TARGET_FILE:comanip-can-dbc> -DARGS=--node=1
                 -DCOMMITTED=${CMAKE_CURRENT_SOURCE_DIR}/comanip.dbc -DOUT=${CMAKE_CURRENT_BINARY_DIR}/comanip.dbc
                 -P ${in_sync})
# 2. The DBC describes the codec's bytes: frames the codec encodes, decoded with canmatrix from the
#    committed DBC, field by field (skipped, with the reason, without python3-canmatrix).
add_test(NAME can_dbc_decodes_the_codec
         COMMAND ${COMANIP_DEBIAN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/check_dbc.py
                 ${CMAKE_CURRENT_SOURCE_DIR}/comanip.dbc $<TARGET_FILE:comanip-can-dbc>)
set_tests_properties(can_dbc_decodes_the_codec PROPERTIES SKIP_RETURN_CODE 77)
# 3. docs/can-protocol.md carries the parameter table the codec derives from the law's gains.
add_test(NAME can_doc_param_table_in_sync
         COMMAND ${CMAKE_COMMAND} -DGEN=$<TARGET_FILE:comanip-can-dbc> -DARGS=--params
                 -DDOC=${PROJECT_SOURCE_DIR}/docs/can-protocol.md -DOUT=${CMAKE_CURRENT_BINARY_DIR}/params.md
                 -P ${in_sync})
# 4. docs/can-protocol.md carries the messages' layout table generated from their descriptors.
add_test(NAME can_doc_layout_table_in_sync
         COMMAND ${CMAKE_COMMAND} -DGEN=$<TARGET_FILE:comanip-can-dbc> -DARGS=--layouts
                 -DDOC=${PROJECT_SOURCE_DIR}/docs/can-protocol.md -DOUT=${CMAKE_CURRENT_BINARY_DIR}/layouts.md
                 -P ${in_sync})
set_tests_properties(can_dbc_in_sync can_dbc_decodes_the_codec can_doc_param_table_in_sync can_doc_layout_table_in_sync
                     PROPERTIES LABELS unit)

# Transports (SocketCAN, socketcand over TCP) and the comanip-can tool.
add_subdirectory(transport)
add_subdirectory(tool)
