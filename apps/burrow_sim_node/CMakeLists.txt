# C++20 (the mission loop); its ROS side is src/ros/bridge/sim_bridge.h, which includes no ROS
# header.
add_executable(burrow_sim_node main.cc)
target_link_libraries(burrow_sim_node PRIVATE burrow::mission burrow::ros_bridge burrow_warnings)
