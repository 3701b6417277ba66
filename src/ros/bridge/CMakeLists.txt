# The ROS-facing half of burrow::ros. ROS 1's generated message headers use
# std::allocator<void>::rebind, which C++20 removed, so these files build as C++17; their public
# headers (bag_recorder.h, bag_cloud_source.h) include no ROS header, and the node's mapping is
# reached through ros/mapping_backend.h (plain C++17), implemented by the C++20 half.
file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_library(burrow_ros_bridge ${sources})
set_target_properties(burrow_ros_bridge PROPERTIES CXX_STANDARD 17 EXPORT_NAME ros_bridge)
target_include_directories(burrow_ros_bridge PUBLIC $<BUILD_INTERFACE:${BURROW_BUILD_INCLUDE_DIR}>)
target_link_libraries(burrow_ros_bridge PUBLIC BurrowROS::ros Eigen3::Eigen
                      PRIVATE burrow_warnings)
add_library(burrow::ros_bridge ALIAS burrow_ros_bridge)
