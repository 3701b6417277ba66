# libFuzzer targets, one file per parser: fuzz/<name>_fuzz.cc becomes the executable
# <name>_fuzz, seeded from fuzz/corpus/<name>/ (scripts/fuzz runs them). Adding a parser's target
# is adding its file here: every target links every library a parser lives in.
# Built by the `fuzz` preset (clang, -fsanitize=fuzzer,address,undefined); see docs/reliability.md.
set(BURROW_FUZZ_LIBS burrow::io burrow::recording burrow::sim burrow::map burrow::map3d xxhash)

# The rosbag reader's target (bag_fuzz) links the ROS bridge and builds as C++17 like it (ROS 1's
# message headers are not C++20, see src/ros/bridge/CMakeLists.txt); without ROS it is left out.
file(GLOB fuzz_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_fuzz.cc)
if(NOT TARGET burrow::ros_bridge)
  list(REMOVE_ITEM fuzz_sources ${CMAKE_CURRENT_SOURCE_DIR}/bag_fuzz.cc)
endif()
add_custom_target(fuzzers)
foreach(source ${fuzz_sources})
  get_filename_component(target ${source} NAME_WE)
  add_executable(${target} ${source})
  target_link_libraries(${target} PRIVATE ${BURROW_FUZZ_LIBS} burrow_warnings)
  if(target STREQUAL "bag_fuzz")
    target_link_libraries(${target} PRIVATE burrow::ros_bridge)
    set_target_properties(${target} PROPERTIES CXX_STANDARD 17)
  endif()
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
  add_dependencies(fuzzers ${target})
endforeach()

# Writes the seed corpora (small valid files made by burrow's own writers) into fuzz/corpus/.
add_executable(fuzz_seeds seeds/make_seeds.cc)
target_link_libraries(fuzz_seeds PRIVATE burrow::io burrow::map burrow_warnings)
# With ROS, also bag_fuzz's seeds (bags written by ros::BagRecorder, whose header has no ROS in it).
if(TARGET burrow::ros_bridge)
  target_link_libraries(fuzz_seeds PRIVATE burrow::ros_bridge)
  target_compile_definitions(fuzz_seeds PRIVATE BURROW_BAG_SEEDS)
endif()
