# Short programs that use burrow as a library (README.md shows the first); built with the
# project and run by the tests (tests/cli/examples_test.cc).
add_executable(map_clouds map_clouds.cc)
target_link_libraries(map_clouds PRIVATE burrow::mapping burrow::recording burrow::io burrow_warnings)
add_executable(plan_path plan_path.cc)
target_link_libraries(plan_path PRIVATE burrow::terrain burrow::io burrow_warnings)
add_executable(small_mission small_mission.cc)
target_link_libraries(small_mission PRIVATE burrow::mission burrow_warnings)
