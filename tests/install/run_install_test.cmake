# ctest: installs the build into a fresh prefix, then configures, builds and runs a tiny
# downstream project that finds the package with find_package(burrow).
# -D BUILD_DIR, SOURCE_DIR, WORK_DIR, CXX_COMPILER, LAUNCHER (may be empty), SANITIZE (may be empty),
# TOOLCHAIN (may be empty: a cross build's toolchain file), EMULATOR (may be empty: what runs the
# cross-built program, a ;-list)
file(REMOVE_RECURSE ${WORK_DIR})
set(prefix ${WORK_DIR}/prefix)

function(run)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "failed (${rc}): ${ARGN}\n${out}\n${err}")
  endif()
  set(last_output "${out}" PARENT_SCOPE)
endfunction()

run(${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${prefix})
foreach(f include/burrow/map/cell.h include/burrow/io/map_file.h lib/cmake/burrow/burrowConfig.cmake
          bin/burrow)
  if(NOT EXISTS ${prefix}/${f})
    message(FATAL_ERROR "not installed: ${f}")
  endif()
endforeach()

set(flags "")
if(SANITIZE)
  set(flags "-fsanitize=${SANITIZE}")
endif()
set(launcher_arg "")
if(LAUNCHER)
  set(launcher_arg "-DCMAKE_CXX_COMPILER_LAUNCHER=${LAUNCHER}")
endif()
set(toolchain_arg "")
if(TOOLCHAIN)
  set(toolchain_arg "-DCMAKE_TOOLCHAIN_FILE=${TOOLCHAIN}")
endif()
run(${CMAKE_COMMAND} -S ${SOURCE_DIR}/tests/install/downstream -B ${WORK_DIR}/build -G Ninja
    -DCMAKE_BUILD_TYPE=Release -DCMAKE_PREFIX_PATH=${prefix} -DCMAKE_CXX_COMPILER=${CXX_COMPILER}
    "-DCMAKE_CXX_FLAGS=${flags}" "-DCMAKE_EXE_LINKER_FLAGS=${flags}" ${launcher_arg} ${toolchain_arg})
run(${CMAKE_COMMAND} --build ${WORK_DIR}/build)
run(${EMULATOR} ${WORK_DIR}/build/downstream ${WORK_DIR}/map.burrow)
set(expected "known 1 checksum_ok 1 height 1.500 variance 0.020 points 1")
string(STRIP "${last_output}" got)
if(NOT got STREQUAL expected)
  message(FATAL_ERROR "downstream printed '${got}', expected '${expected}'")
endif()
message(STATUS "downstream: ${got}")
