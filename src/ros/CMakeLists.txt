# burrow::ros: the ROS 1 adapter. bridge/ (C++17, links ROS) converts PointCloud2 and tf, writes
# and reads bags, and runs the node's ROS side; this folder (C++20, no ROS header) holds the
# node's parameters as an explorer config, the mapping behind the node, and the offline build
# of a map from a recording. The core modules know nothing of ROS.
add_subdirectory(bridge)
burrow_module(ros PUBLIC burrow::robot burrow::report burrow::explore burrow::sensor burrow::ros_bridge)
