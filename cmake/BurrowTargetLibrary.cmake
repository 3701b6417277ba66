# burrow_find_library(<var> <name>): find_library(<var> NAMES <name>) and, when that finds
# nothing in a cross build on Debian multiarch, the library's versioned file in the target's
# multiarch directory (lib<name>.so.<version>), linked by its full path.
#
# Some of Debian's -dev packages cannot be installed for a second architecture beside the
# native ones (ROS's depend on architecture-independent packages that are not marked
# Multi-Arch: foreign; liboctomap-dev's CMake config differs between architectures; see
# docs/arm64.md), so an arm64 cross build on an x86-64 machine has the target's shared libraries
# (their runtime packages, which install) and the headers (the same for every architecture)
# but not the unversioned lib<name>.so link that the -dev package adds.
function(burrow_find_library var name)
  find_library(${var} NAMES ${name})
  if(NOT ${var} AND CMAKE_CROSSCOMPILING AND CMAKE_LIBRARY_ARCHITECTURE)
    set(found "")
    foreach(dir /usr/lib/${CMAKE_LIBRARY_ARCHITECTURE} /lib/${CMAKE_LIBRARY_ARCHITECTURE})
      file(GLOB candidates "${CMAKE_SYSROOT}${dir}/lib${name}.so.*")
      if(candidates)
        list(SORT candidates)
        list(GET candidates 0 found)
        break()
      endif()
    endforeach()
    if(found)
      set(${var} ${found} CACHE FILEPATH "lib${name} (the target's versioned shared library)" FORCE)
    endif()
  endif()
endfunction()
