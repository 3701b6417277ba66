# burrow_module(<name> [PUBLIC deps...] [PRIVATE deps...])
# Declares the library burrow_<name> (alias burrow::<name>) from src/<name>/*.cc; a module with
# headers only becomes an INTERFACE library. Headers are included as "burrow/<name>/file.h".
function(burrow_module name)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
  if(sources)
    add_library(burrow_${name} ${sources})
    target_include_directories(burrow_${name} PUBLIC $<BUILD_INTERFACE:${BURROW_BUILD_INCLUDE_DIR}>)
    target_link_libraries(burrow_${name} ${ARGN})
    target_link_libraries(burrow_${name} PRIVATE burrow_warnings)
    # Position-independent, so that a shared object links these static libraries as the CLI
    # does: the Python module (python/), or a user's own after `make install`. Without semantic
    # interposition (no one interposes these symbols) GCC inlines and calls directly within a
    # library as in code for an executable, and the linker resolves the rest as before in the
    # (position-independent) executables: the code and its results are the same.
    set_target_properties(burrow_${name} PROPERTIES POSITION_INDEPENDENT_CODE ON)
    target_compile_options(burrow_${name} PRIVATE -fno-semantic-interposition)
  else()
    cmake_parse_arguments(dep "" "" "PUBLIC;PRIVATE" ${ARGN})
    add_library(burrow_${name} INTERFACE)
    target_include_directories(burrow_${name} INTERFACE $<BUILD_INTERFACE:${BURROW_BUILD_INCLUDE_DIR}>)
    target_link_libraries(burrow_${name} INTERFACE ${dep_PUBLIC} ${dep_PRIVATE})
  endif()
  add_library(burrow::${name} ALIAS burrow_${name})
  set_target_properties(burrow_${name} PROPERTIES EXPORT_NAME ${name})
endfunction()
