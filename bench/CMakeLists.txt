# The access benchmark as a library (the CLI's `burrow bench access`) and the Google Benchmark
# micro-benchmarks of the hot paths.
add_library(burrow_bench_access access_benchmark.cc terrain_benchmark.cc)
target_include_directories(burrow_bench_access PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(burrow_bench_access PUBLIC burrow::map burrow::sim burrow::terrain nlohmann_json::nlohmann_json
                                          PRIVATE burrow_warnings)

if(BURROW_MICROBENCH)
  file(GLOB micro_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/micro/*.cc)
  add_executable(burrow_microbench ${micro_sources})
  target_link_libraries(burrow_microbench PRIVATE burrow_bench_access burrow::map burrow::sim
                                                  burrow::terrain burrow::explore burrow::mission
                                                  benchmark::benchmark burrow_warnings)
endif()

# `burrow bench paper`: the paper's Tables 1-3 (a recorded mission replayed through every storage,
# memory per world) with OctoMap as a peer.
find_package(octomap REQUIRED)
if(CMAKE_CROSSCOMPILING)
  # octomap-config.cmake is in share/ and names the libraries of the architecture whose
  # liboctomap-dev installed it (it cannot be installed for two: docs/arm64.md): the target's are
  # looked up instead.
  include(${PROJECT_SOURCE_DIR}/cmake/BurrowTargetLibrary.cmake)
  burrow_find_library(BURROW_OCTOMAP_LIBRARY octomap)
  burrow_find_library(BURROW_OCTOMATH_LIBRARY octomath)
  if(NOT BURROW_OCTOMAP_LIBRARY OR NOT BURROW_OCTOMATH_LIBRARY)
    message(FATAL_ERROR "The target's liboctomap and liboctomath were not found")
  endif()
  set(OCTOMAP_LIBRARIES ${BURROW_OCTOMAP_LIBRARY} ${BURROW_OCTOMATH_LIBRARY})
endif()
if(BURROW_MICROBENCH)
  # The 3D map's benchmarks (micro/map3d_bench.cc) insert the same scan into octomap::OcTree.
  target_include_directories(burrow_microbench SYSTEM PRIVATE ${OCTOMAP_INCLUDE_DIRS})
  # The tests' tunnel scan and OctoMap helpers (tests/map3d), so both measure the same scan.
  target_include_directories(burrow_microbench PRIVATE ${PROJECT_SOURCE_DIR}/tests/map3d)
  target_link_libraries(burrow_microbench PRIVATE burrow::map3d ${OCTOMAP_LIBRARIES})
endif()
add_library(burrow_bench_paper paper_benchmark.cc paper_outputs.cc bar_chart.cc)
target_include_directories(burrow_bench_paper PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_include_directories(burrow_bench_paper SYSTEM PRIVATE ${OCTOMAP_INCLUDE_DIRS})
target_link_libraries(burrow_bench_paper PUBLIC burrow::mission burrow::io
                                         PRIVATE ${OCTOMAP_LIBRARIES} burrow_warnings)
# The same nlohmann::json code in every file: one translation unit per library.
set_target_properties(burrow_bench_access burrow_bench_paper PROPERTIES UNITY_BUILD ON
                                                                        UNITY_BUILD_BATCH_SIZE 0)
