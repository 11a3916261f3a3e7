# Link-time optimisation for the host simulator's path (not in Debug, nor when cross-compiling):
# the firmware library as built for the host, the plant, the runner, comanip-sim and the
# benchmark. Measured on the paper scenario (docs/simulation.md, "Speed"): the whole path
# link-time optimised ran ~5 % faster; the simulator's libraries without the firmware's ran
# slower, so it is all or nothing. The same code, so the same results bit for bit.
if(NOT CMAKE_CROSSCOMPILING)
  include(CheckIPOSupported)
  check_ipo_supported(RESULT comanip_ipo_supported OUTPUT comanip_ipo_output LANGUAGES CXX)
endif()
function(comanip_sim_lto target)
  if(comanip_ipo_supported)
    set_target_properties(${target} PROPERTIES INTERPROCEDURAL_OPTIMIZATION_RELEASE ON
                          INTERPROCEDURAL_OPTIMIZATION_RELWITHDEBINFO ON INTERPROCEDURAL_OPTIMIZATION_MINSIZEREL ON)
  endif()
endfunction()
