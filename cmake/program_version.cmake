# `--version` of a host program: comanip_program_version(TARGET) gives TARGET the header
# comanip_build_id.h (COMANIP_VERSION: project(... VERSION); COMANIP_GIT_DESCRIBE: `git describe
# --always --dirty`, "unknown" outside a git tree), written by cmake/build_id.cmake at each build
# and rewritten only when the git state changes (so an unchanged tree relinks nothing).
function(comanip_program_version target)
  set(dir ${CMAKE_CURRENT_BINARY_DIR}/generated/${target})
  set(header ${dir}/comanip_build_id.h)
  add_custom_target(${target}_build_id
    COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DOUT=${header} -DVERSION=${PROJECT_VERSION}
            -P ${PROJECT_SOURCE_DIR}/cmake/build_id.cmake
    BYPRODUCTS ${header}
    COMMENT "${target}: build id"
    VERBATIM)
  target_include_directories(${target} PRIVATE ${dir})
  add_dependencies(${target} ${target}_build_id)
endfunction()
