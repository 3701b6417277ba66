# C++17: it includes ROS headers (see src/ros/bridge/CMakeLists.txt).
add_executable(burrow_node main.cc ros_node.cc)
set_target_properties(burrow_node PROPERTIES CXX_STANDARD 17)
target_link_libraries(burrow_node PRIVATE burrow::ros burrow::ros_bridge burrow_warnings)
