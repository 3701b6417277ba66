// Fuzz target: the rosbag reader (ros::BagCloudSource, over librosbag). The input is the bag
// file, opened with the default options (clouds on /points, poses map -> cloud frame from the
// bag's /tf and /tf_static), and every cloud is read to the end.
//
// bag_cloud_source.h promises std::runtime_error naming the file for every unreadable bag or
// malformed message, so an exception that does not name the file (an error of librosbag, tf2 or
// ROS's deserialisation let through unwrapped) is a finding, as is any other exception, a crash,
// a hang or an allocation of what a size field claims. Built as C++17 with the ROS bridge (see
// fuzz/CMakeLists.txt), only when ROS is found.

#include <rosbag/bag.h>

#include <cmath>
#include <cstdlib>
#include <stdexcept>
#include <string>

#include "burrow/ros/bridge/bag_cloud_source.h"
#include "fuzz_input.h"

// librosbag loads its encryption plugin library (through pluginlib) for every bag it opens and
// unloads it with the bag. Under libFuzzer, that dlopen/dlclose per input leaves allocations
// unmatched, so libFuzzer runs LeakSanitizer after every input (7 times slower). One bag kept
// open for the whole run keeps the library loaded; the file itself is removed at once.
extern "C" int LLVMFuzzerInitialize(int*, char***) {
  static rosbag::Bag* const kept = [] {
    const std::filesystem::path path = burrow::fuzz::write_input("kept.bag", nullptr, 0);
    auto* bag = new rosbag::Bag(path.string(), rosbag::bagmode::Write);
    std::filesystem::remove(path);
    return bag;
  }();
  (void)kept;
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace fuzz = burrow::fuzz;
  namespace sensor = burrow::sensor;
  const std::filesystem::path path = fuzz::write_input("input.bag", data, size);
  try {
    burrow::ros::BagCloudSource source(path);
    sensor::StampedCloud cloud;
    std::int64_t clouds = 0;
    while (source.next(cloud)) {
      ++clouds;
      // The points are what a mapper reads: touch them all. from_point_cloud2 skips the
      // non-finite ones, so every point here must be finite.
      for (const auto& p : cloud.points.points) {
        if (!p.allFinite()) std::abort();
      }
    }
    if (clouds + source.dropped_without_tf() != source.clouds_read()) std::abort();
  } catch (const std::runtime_error& e) {
    if (std::string(e.what()).find(path.string()) == std::string::npos) std::abort();
  }
  return 0;
}
