# Finds Debian's ROS 1 (roscpp, rosbag_storage, tf2, tf2_ros, diagnostic_updater and the message
# headers) and defines
# the imported target BurrowROS::ros. Debian's catkin-generated CMake configs need catkin (not
# packaged) and its pkg-config files name pluginlib.pc (not shipped), so neither can be used as
# is: the headers and libraries are found directly. Sets BurrowROS_FOUND.
set(_burrow_ros_headers
    ros/ros.h rosbag/bag.h tf2/buffer_core.h tf2_ros/transform_listener.h
    sensor_msgs/PointCloud2.h nav_msgs/OccupancyGrid.h nav_msgs/Odometry.h nav_msgs/Path.h
    visualization_msgs/MarkerArray.h geometry_msgs/Twist.h std_srvs/Trigger.h tf2_msgs/TFMessage.h
    diagnostic_updater/diagnostic_updater.h diagnostic_msgs/DiagnosticArray.h
    pluginlib/class_loader.hpp class_loader/multi_library_class_loader.hpp
    ament_index_cpp/get_package_prefix.hpp rcpputils/shared_library.hpp rcutils/logging_macros.h
    tinyxml2.h)
set(_burrow_ros_libs
    roscpp rosbag_storage roslz4 rostime roscpp_serialization rosconsole xmlrpcpp cpp_common tf2
    tf2_ros diagnostic_updater console_bridge boost_filesystem boost_system boost_thread)

set(BurrowROS_FOUND TRUE)
set(_burrow_ros_include_dirs "")
foreach(h IN LISTS _burrow_ros_headers)
  string(MAKE_C_IDENTIFIER "${h}" var)
  # rosbag/bag.h includes pluginlib/class_loader.hpp (Debian's is the ROS 2 pluginlib, which
  # includes class_loader, ament_index_cpp, rcpputils, rcutils), each installed one level down.
  find_path(BurrowROS_${var}_DIR NAMES ${h}
            PATH_SUFFIXES pluginlib class_loader ament_index_cpp rcpputils rcutils)
  if(BurrowROS_${var}_DIR)
    list(APPEND _burrow_ros_include_dirs ${BurrowROS_${var}_DIR})
  else()
    set(BurrowROS_FOUND FALSE)
    set(BurrowROS_MISSING "${BurrowROS_MISSING} ${h}")
  endif()
endforeach()
include(${CMAKE_CURRENT_LIST_DIR}/BurrowTargetLibrary.cmake)
set(_burrow_ros_libraries "")
foreach(l IN LISTS _burrow_ros_libs)
  # A cross build links the target's runtime libraries by their versioned name (the ROS -dev
  # packages do not install for a second architecture: docs/arm64.md).
  burrow_find_library(BurrowROS_${l}_LIBRARY ${l})
  if(BurrowROS_${l}_LIBRARY)
    list(APPEND _burrow_ros_libraries ${BurrowROS_${l}_LIBRARY})
  else()
    set(BurrowROS_FOUND FALSE)
    set(BurrowROS_MISSING "${BurrowROS_MISSING} lib${l}")
  endif()
endforeach()
find_program(BurrowROS_ROSCORE roscore)
find_program(BurrowROS_ROSBAG rosbag)

if(BurrowROS_FOUND AND NOT TARGET BurrowROS::ros)
  list(REMOVE_DUPLICATES _burrow_ros_include_dirs)
  add_library(BurrowROS::ros INTERFACE IMPORTED)
  # SYSTEM: ROS headers are not ours to fix for -Wconversion/-Wshadow.
  set_target_properties(BurrowROS::ros PROPERTIES
    INTERFACE_SYSTEM_INCLUDE_DIRECTORIES "${_burrow_ros_include_dirs}"
    INTERFACE_INCLUDE_DIRECTORIES "${_burrow_ros_include_dirs}"
    INTERFACE_LINK_LIBRARIES "${_burrow_ros_libraries}")
endif()
if(NOT BurrowROS_FOUND AND NOT BurrowROS_FIND_QUIETLY)
  message(STATUS "ROS 1 not found (missing:${BurrowROS_MISSING})")
endif()
