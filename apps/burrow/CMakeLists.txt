file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_executable(burrow ${sources})
target_link_libraries(burrow PRIVATE burrow::map burrow::terrain burrow::sensor burrow::io
                                     burrow::sim burrow::mission burrow::offline burrow::recording burrow_bench_access
                                     burrow_bench_paper CLI11::CLI11
                                     nlohmann_json::nlohmann_json burrow_warnings)
if(BURROW_WITH_ROS)
  target_link_libraries(burrow PRIVATE burrow::ros)
  target_compile_definitions(burrow PRIVATE BURROW_WITH_ROS=1)
endif()
# Every command file instantiates the same CLI11 and nlohmann::json code (CLI11 2.1 is
# header-only): compiled as one translation unit, that code is generated once, not per command
# (under ASan each command file took about 40 s on its own).
set_target_properties(burrow PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 0)
