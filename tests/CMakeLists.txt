include(GoogleTest)

# The programs the tests start (the CLI, the ROS nodes). In a cross build they run through the
# emulator (CMAKE_CROSSCOMPILING_EMULATOR, qemu-user): a test starts a small script that execs the
# emulator on the program, so that the tests need no binfmt_misc registration to start them
# (docs/arm64.md).
function(burrow_test_program var target)
  if(CMAKE_CROSSCOMPILING AND CMAKE_CROSSCOMPILING_EMULATOR)
    list(JOIN CMAKE_CROSSCOMPILING_EMULATOR " " emulator)
    set(script ${PROJECT_BINARY_DIR}/emulated/${target})
    file(GENERATE OUTPUT ${script}
         CONTENT "#!/bin/sh\nexec ${emulator} \"$<TARGET_FILE:${target}>\" \"$@\"\n"
         FILE_PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE
                          WORLD_READ WORLD_EXECUTE)
    set(${var} ${script} PARENT_SCOPE)
  else()
    set(${var} $<TARGET_FILE:${target}> PARENT_SCOPE)
  endif()
endfunction()
burrow_test_program(burrow_cli burrow)
burrow_test_program(example_map_clouds map_clouds)
burrow_test_program(example_plan_path plan_path)
burrow_test_program(example_small_mission small_mission)

# One test binary per module: tests/<module>/*_test.cc linked against the module's libraries.
function(burrow_module_tests module)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/*_test.cc)
  if(NOT sources)
    return()
  endif()
  add_executable(${module}_tests ${sources})
  # Test files of a module repeat the same gtest, Eigen and nlohmann::json instantiations: built
  # in batches of translation units, each batch generates that code once (the biggest part of
  # the test build's time, three builds of it in CI).
  set_target_properties(${module}_tests PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 8)
  target_link_libraries(${module}_tests PRIVATE ${ARGN} burrow_warnings GTest::gtest_main GTest::gmock)
  target_compile_definitions(${module}_tests PRIVATE
    BURROW_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared"
    BURROW_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    BURROW_CLI="${burrow_cli}")
  gtest_discover_tests(${module}_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600 LABELS ${module})
endfunction()

burrow_module_tests(map burrow::map)
# The 3D map's tests and its .bt export's (tests/io) check them against OctoMap itself.
find_package(octomap REQUIRED)
function(burrow_link_octomap target)
  target_include_directories(${target} SYSTEM PRIVATE ${OCTOMAP_INCLUDE_DIRS})
  if(CMAKE_CROSSCOMPILING)
    # The target's libraries, as bench/CMakeLists.txt finds them (its cache variables).
    target_link_libraries(${target} PRIVATE ${BURROW_OCTOMAP_LIBRARY} ${BURROW_OCTOMATH_LIBRARY})
  else()
    target_link_libraries(${target} PRIVATE ${OCTOMAP_LIBRARIES})
  endif()
endfunction()
burrow_module_tests(map3d burrow::map3d)
burrow_link_octomap(map3d_tests)
burrow_module_tests(terrain burrow::terrain burrow::map)
burrow_module_tests(sensor burrow::sensor burrow::map)
burrow_module_tests(mapping burrow::mapping)
burrow_module_tests(control burrow::control)
burrow_module_tests(explore burrow::explore)
burrow_module_tests(io burrow::io burrow::map)
burrow_link_octomap(io_tests)
burrow_module_tests(recording burrow::recording)
burrow_module_tests(report burrow::report)
burrow_module_tests(offline burrow::offline)
burrow_module_tests(robot burrow::robot)
burrow_module_tests(sim burrow::sim burrow::map)
burrow_module_tests(mission burrow::mission)
burrow_module_tests(cli burrow::io burrow::map nlohmann_json::nlohmann_json)
target_compile_definitions(cli_tests PRIVATE BURROW_EXAMPLE_MAP_CLOUDS="${example_map_clouds}"
                                            BURROW_EXAMPLE_PLAN_PATH="${example_plan_path}"
                                            BURROW_EXAMPLE_SMALL_MISSION="${example_small_mission}")
add_dependencies(cli_tests map_clouds plan_path small_mission)
burrow_module_tests(bench burrow_bench_paper)

# `cmake --install` into a temporary prefix, then a downstream project built against it.
add_test(NAME install.find_package
         COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
                 -DWORK_DIR=${PROJECT_BINARY_DIR}/install_test -DCXX_COMPILER=${CMAKE_CXX_COMPILER}
                 -DLAUNCHER=${CMAKE_CXX_COMPILER_LAUNCHER} -DSANITIZE=${BURROW_SANITIZE}
                 -DTOOLCHAIN=${CMAKE_TOOLCHAIN_FILE} "-DEMULATOR=${CMAKE_CROSSCOMPILING_EMULATOR}"
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/install/run_install_test.cmake)
set_tests_properties(install.find_package PROPERTIES TIMEOUT 300)
if(BURROW_WITH_ROS)
  # The ROS side (C++17: it includes ROS message headers, see src/ros/bridge/CMakeLists.txt).
  burrow_module_tests(ros_bridge burrow::ros_bridge)
  set_target_properties(ros_bridge_tests PROPERTIES CXX_STANDARD 17)
  # Bag round trip, parameters, and the node against a real roscore and rosbag play.
  burrow_module_tests(ros burrow::ros burrow::io burrow::mission)
  burrow_test_program(burrow_node_program burrow_node)
  burrow_test_program(burrow_sim_node_program burrow_sim_node)
  target_compile_definitions(ros_tests PRIVATE BURROW_NODE="${burrow_node_program}"
                                               BURROW_SIM_NODE="${burrow_sim_node_program}")
  add_dependencies(ros_tests burrow burrow_node burrow_sim_node)
endif()

# The fuzz targets' seeds and every input a fuzzer once crashed on (fuzz/regressions/<target>/),
# replayed through the target's code without libFuzzer: a regression test per target.
# bag_fuzz (the rosbag reader) needs the ROS bridge and C++17, as in fuzz/CMakeLists.txt.
file(GLOB fuzz_targets CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/fuzz/*_fuzz.cc)
if(NOT TARGET burrow::ros_bridge)
  list(REMOVE_ITEM fuzz_targets ${PROJECT_SOURCE_DIR}/fuzz/bag_fuzz.cc)
endif()
foreach(source ${fuzz_targets})
  get_filename_component(target ${source} NAME_WE)
  add_executable(${target}_replay ${PROJECT_SOURCE_DIR}/fuzz/replay_main.cc ${source})
  target_link_libraries(${target}_replay PRIVATE burrow::io burrow::recording burrow::sim burrow::map xxhash
                                                 burrow_warnings)
  if(target STREQUAL "bag_fuzz")
    target_link_libraries(${target}_replay PRIVATE burrow::ros_bridge)
    set_target_properties(${target}_replay PROPERTIES CXX_STANDARD 17)
  endif()
  add_test(NAME FuzzReplay.${target}
           COMMAND ${target}_replay ${PROJECT_SOURCE_DIR}/fuzz/corpus/${target}
                   ${PROJECT_SOURCE_DIR}/fuzz/regressions/${target})
  set_tests_properties(FuzzReplay.${target} PROPERTIES
    ENVIRONMENT "LSAN_OPTIONS=suppressions=${PROJECT_SOURCE_DIR}/fuzz/lsan.supp" TIMEOUT 120)
endforeach()

# The label `slow` on the tests that need more than 2 s natively, once ctest has read the
# discovered ones (gtest_discover_tests adds its files to this list first).
set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${CMAKE_CURRENT_SOURCE_DIR}/slow_tests.cmake)

# The Python module's pytest suite (tests/python), against the module in the build tree: the
# tests marked slow (more than a second each: missions, the shared RGB-D frames) run as a test
# of their own, labelled `slow` like the other such tests (slow_tests.cmake).
if(BURROW_WITH_PYTHON)
  set(burrow_pytest_env
      "PYTHONPATH=${PROJECT_BINARY_DIR}/python;BURROW_EXAMPLE_MAP_CLOUDS=$<TARGET_FILE:map_clouds>;BURROW_CLI=$<TARGET_FILE:burrow>;BURROW_SHARED_DIR=${PROJECT_SOURCE_DIR}/../shared")
  add_test(NAME python.pytest
           COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider -m "not slow"
                   ${CMAKE_CURRENT_SOURCE_DIR}/python)
  add_test(NAME python.pytest_slow
           COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider -m slow
                   ${CMAKE_CURRENT_SOURCE_DIR}/python)
  set_tests_properties(python.pytest PROPERTIES LABELS python TIMEOUT 300 ENVIRONMENT
                       "${burrow_pytest_env}")
  set_tests_properties(python.pytest_slow PROPERTIES LABELS "python;slow" TIMEOUT 300 ENVIRONMENT
                       "${burrow_pytest_env}")
endif()
