# Warning set of DEVELOPERS.md: warning-clean under -Wall -Wextra -Wconversion -Wdouble-promotion.
# COMANIP_WERROR (on in CI) turns them into errors. Third-party headers (Eigen, GoogleTest) are
# included as SYSTEM, so only the project's own code is held to this. (-Wnull-dereference is left out:
# GCC 12 reports false positives inside libstdc++'s std::string at -O2.)
option(COMANIP_WERROR "Treat warnings as errors" OFF)

set(COMANIP_WARNING_FLAGS
  -Wall -Wextra -Wconversion -Wsign-conversion -Wdouble-promotion -Wshadow -Wpedantic
  -Wnon-virtual-dtor -Wold-style-cast -Wcast-align)
function(comanip_warnings target)
  target_compile_options(${target} PRIVATE ${COMANIP_WARNING_FLAGS})
  if(COMANIP_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
endfunction()
# The same for a link that generates code (link-time optimisation): what GCC finds there, after
# inlining across files, is held to the same set.
function(comanip_link_warnings target)
  target_link_options(${target} PRIVATE ${COMANIP_WARNING_FLAGS})
  if(COMANIP_WERROR)
    target_link_options(${target} PRIVATE -Werror)
  endif()
endfunction()
