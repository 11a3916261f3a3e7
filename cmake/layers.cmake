# The layers as build targets, from the one table cmake/layers.json (docs/architecture.md).
#
# Each folder's CMakeLists.txt creates its layer's targets with their sources and external
# libraries (Eigen, fmt, toml++, ...); comanip_link_layers(), called once at the end of the top
# level, links each layer's targets to the targets of the layers it uses, as the table says,
# and gives them the repository root as include root. So a layer links exactly what the table
# lets it include, and scripts/check_layers.py (ctest `layering`) fails on an #include that runs
# against the table, or on a use the layer never includes.
#
# A layer's "build" is "cross" (built only by the STM32F405 preset), "host", or both (absent):
# a target the table names for this build must exist.

function(comanip_link_layers)
  set(table_file ${PROJECT_SOURCE_DIR}/cmake/layers.json)
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${table_file})
  file(READ ${table_file} table)
  if(CMAKE_CROSSCOMPILING)
    set(this_build cross)
  else()
    set(this_build host)
  endif()

  string(JSON count LENGTH "${table}" layers)
  math(EXPR last "${count} - 1")
  # First pass: each layer's targets in this build.
  foreach(i RANGE ${last})
    string(JSON name GET "${table}" layers ${i} name)
    string(JSON build ERROR_VARIABLE no_build GET "${table}" layers ${i} build)
    if(no_build)
      set(build "")
    endif()
    set(targets "")
    if(build STREQUAL "" OR build STREQUAL this_build)
      string(JSON n LENGTH "${table}" layers ${i} targets)
      if(n GREATER 0)
        math(EXPR n_last "${n} - 1")
        foreach(k RANGE ${n_last})
          string(JSON t GET "${table}" layers ${i} targets ${k})
          if(NOT TARGET ${t})
            message(FATAL_ERROR "cmake/layers.json: layer ${name} names target ${t}, which this build does not define")
          endif()
          list(APPEND targets ${t})
        endforeach()
      endif()
    endif()
    set(layer_targets_${name} "${targets}")
    list(APPEND all_layer_targets ${targets})
  endforeach()

  # Second pass: link each layer's targets to those of the layers it uses.
  foreach(i RANGE ${last})
    string(JSON name GET "${table}" layers ${i} name)
    if(NOT layer_targets_${name})
      continue()
    endif()
    string(JSON n_uses LENGTH "${table}" layers ${i} uses)
    set(used "")
    if(n_uses GREATER 0)
      math(EXPR u_last "${n_uses} - 1")
      foreach(k RANGE ${u_last})
        string(JSON use GET "${table}" layers ${i} uses ${k})
        list(APPEND used ${layer_targets_${use}})
      endforeach()
    endif()
    foreach(t ${layer_targets_${name}})
      get_target_property(type ${t} TYPE)
      if(type STREQUAL "INTERFACE_LIBRARY")
        set(scope INTERFACE)
      else()
        set(scope PUBLIC)
      endif()
      # A layer target linked by hand to another layer's, past the table, is refused here: the
      # table stays the one place that says which layer uses which.
      foreach(property LINK_LIBRARIES INTERFACE_LINK_LIBRARIES)
        get_target_property(linked ${t} ${property})
        if(NOT linked)
          continue()
        endif()
        foreach(lib ${linked})
          if(lib IN_LIST all_layer_targets AND NOT lib IN_LIST used)
            message(FATAL_ERROR "${t} links ${lib} by hand: say it in cmake/layers.json (layer ${name}'s uses) instead")
          endif()
        endforeach()
      endforeach()
      target_include_directories(${t} ${scope} ${PROJECT_SOURCE_DIR})
      if(used)
        target_link_libraries(${t} ${scope} ${used})
      endif()
    endforeach()
  endforeach()
endfunction()
