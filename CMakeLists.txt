cmake_minimum_required(VERSION 3.25)
project(burrow VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

option(BURROW_WERROR "Treat warnings as errors" OFF)
set(BURROW_SANITIZE "" CACHE STRING "Comma-separated sanitizers (e.g. address,undefined)")
option(BURROW_FUZZ "Build the libFuzzer targets under fuzz/ (clang; see the fuzz preset)" OFF)
set(BURROW_FUZZ_SANITIZE "address,undefined" CACHE STRING
    "Sanitizers of the fuzz build (the fuzz-ubsan preset leaves out address: see docs/reliability.md)")
# No test runs the Google Benchmark binary; the asan preset leaves it out to save CI build time
# (the release build, which CI builds too, keeps it compiling).
option(BURROW_MICROBENCH "Build burrow_microbench (Google Benchmark)" ON)

# No contraction of a * b + c into a fused multiply-add: the result would depend on whether the
# CPU (or a clone of a row kernel, map/cpu_dispatch.h) has FMA. Baseline x86-64 has none, so
# this changes nothing there and keeps every other build's maps bit for bit the same.
add_compile_options(-ffp-contract=off)
# The same for Eigen's own NEON code, which -ffp-contract does not reach: its packet
# multiply-add is a fused vfmaq whenever __ARM_FEATURE_FMA is defined (every aarch64 core), and
# separate multiplies and adds under SSE2. Without the macro it is the latter on arm64 too, so
# poses composed by Eigen round as on x86-64 (docs/arm64.md).
if(CMAKE_SYSTEM_PROCESSOR MATCHES "^(aarch64|arm64|ARM64)$")
  add_compile_options(-U__ARM_FEATURE_FMA)
endif()
# No floating-point exception is ever looked at (no <cfenv>), so the compiler may evaluate a
# comparison or a select without keeping its traps: what lets loops with selects vectorise.
# It changes no value.
add_compile_options(-fno-trapping-math)
# Nothing reads errno after a math function either, so sqrt need not set it for a negative
# argument: without this every std::sqrt is a call the vectoriser cannot take. It changes no value
# (sqrt is exactly rounded in every instruction set).
add_compile_options(-fno-math-errno)

add_library(burrow_warnings INTERFACE)
target_compile_options(burrow_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
                                                 -Wno-sign-conversion)
if(BURROW_WERROR)
  target_compile_options(burrow_warnings INTERFACE -Werror)
endif()
if(BURROW_SANITIZE)
  add_compile_options(-fsanitize=${BURROW_SANITIZE} -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=${BURROW_SANITIZE})
endif()
if(BURROW_FUZZ)
  # Coverage instrumentation everywhere; the fuzz targets link libFuzzer's main (fuzz/).
  add_compile_options(-fsanitize=fuzzer-no-link,${BURROW_FUZZ_SANITIZE} -fno-omit-frame-pointer
                      -fno-sanitize-recover=all)
  add_link_options(-fsanitize=${BURROW_FUZZ_SANITIZE})
endif()

# Every header is included as "burrow/<module>/file.h", in the source tree as after
# `make install`, so that burrow's names cannot collide with a user's own "map/..." headers. In
# the build tree, include/burrow is a link to src/.
set(BURROW_BUILD_INCLUDE_DIR ${PROJECT_BINARY_DIR}/include)
file(MAKE_DIRECTORY ${BURROW_BUILD_INCLUDE_DIR})
file(CREATE_LINK ${PROJECT_SOURCE_DIR}/src ${BURROW_BUILD_INCLUDE_DIR}/burrow SYMBOLIC)
include(cmake/BurrowModule.cmake)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(PNG REQUIRED)
find_package(GTest REQUIRED)
find_package(benchmark REQUIRED)
# LEMON's TSP heuristics (header-only use). Its CMake config is in the native lib/<arch> only
# and liblemon-dev does not install for a second architecture: a cross build takes the headers.
find_package(lemon CONFIG QUIET)
if(NOT lemon_FOUND)
  find_path(LEMON_INCLUDE_DIRS lemon/opt2_tsp.h REQUIRED)
endif()

# Modules, lowest first: each depends only on those above it.
add_subdirectory(src/map)      # the elevation map and its storages (no I/O, no simulator)
add_subdirectory(src/map3d)    # the 3D occupancy map (OctoMap's sensor model), its storages and insertion
add_subdirectory(src/terrain)  # processes that run on the map (traversability, ...)
add_subdirectory(src/sensor)   # point clouds, noise models, cloud -> measurements
add_subdirectory(src/mapping)  # clouds + poses -> the elevation map (ElevationMapper)
add_subdirectory(src/control)  # path following
add_subdirectory(src/explore)  # exploration loop: goals, global memory, route graph
add_subdirectory(src/io)       # .npy, PNG
add_subdirectory(src/recording)  # recorded data files (PCD, PLY, xyz, depth images) as cloud streams
add_subdirectory(src/report)   # what a run writes: map outputs, report.json and its page
add_subdirectory(src/robot)    # robot and sensor profiles, the explorer configuration they give
add_subdirectory(src/offline)  # a map from a recorded stream (`burrow map`), without the simulator
add_subdirectory(src/sim)      # the simulator: worlds, sensors, robots, drift; procedural scenes
add_subdirectory(src/mission)  # a whole simulated mission and its outputs

# The ROS 1 adapter (src/ros, apps/burrow_node): built when Debian's ROS 1 is found.
list(APPEND CMAKE_MODULE_PATH ${PROJECT_SOURCE_DIR}/cmake)
find_package(BurrowROS)
option(BURROW_WITH_ROS "Build the ROS 1 node, rosbag record and replay" ${BurrowROS_FOUND})
if(BURROW_WITH_ROS)
  if(NOT BurrowROS_FOUND)
    message(FATAL_ERROR "BURROW_WITH_ROS is ON but ROS 1 was not found:${BurrowROS_MISSING}")
  endif()
  add_subdirectory(src/ros)  # PointCloud2 conversion, bag writer, bag CloudSource
endif()
add_subdirectory(bench)        # benchmarks (library for the CLI + Google Benchmark binary)
add_subdirectory(apps/burrow)  # the CLI
add_subdirectory(examples)     # the library used from a program of one's own
# The Python module (pybind11, docs/python.md): built when Debian's pybind11 and python3 are
# there; not under the sanitizers (python3 itself is not built with them).
# Debian's python3, the one its python3-numpy and python3-pytest belong to (not another on PATH).
if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "The python3 the module is built for")
endif()
set(burrow_python_default OFF)
if(NOT BURROW_SANITIZE AND NOT BURROW_FUZZ AND NOT CMAKE_CROSSCOMPILING)
  find_package(Python 3 QUIET COMPONENTS Interpreter Development.Module)
  if(Python_FOUND)
    find_package(pybind11 CONFIG QUIET)
  endif()
endif()
if(Python_FOUND AND pybind11_FOUND)
  set(burrow_python_default ON)
endif()
option(BURROW_WITH_PYTHON "Build the burrow Python module" ${burrow_python_default})
if(BURROW_WITH_PYTHON)
  add_subdirectory(python)
endif()
include(cmake/BurrowInstall.cmake)  # make install, find_package(burrow)
if(BURROW_WITH_ROS)
  add_subdirectory(apps/burrow_node)  # the ROS 1 node
  add_subdirectory(apps/burrow_sim_node)  # the simulator behind ROS
endif()
if(BURROW_FUZZ)
  add_subdirectory(fuzz)       # libFuzzer targets, one per parser
endif()
# Mapping recorded data (`burrow map`'s library, the ROS node) does not link the simulator.
include(cmake/BurrowLinkCheck.cmake)
burrow_check_links_exclude(burrow_offline FORBIDDEN burrow_sim burrow_mission embree assimp::assimp)
if(BURROW_WITH_ROS)
  burrow_check_links_exclude(burrow_node FORBIDDEN burrow_sim burrow_mission embree assimp::assimp)
endif()

enable_testing()
add_subdirectory(tests)
