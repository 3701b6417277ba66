#pragma once

// A recorded sensor stream as the offline mapper and the ROS adapter see it: clouds in the
// sensor's frame, each with its time and the sensor's pose in the map frame.

#include <string>

#include "burrow/sensor/point_cloud.h"

namespace burrow::sensor {

struct StampedCloud {
  double stamp_s = 0.0;
  PointCloud points;                    ///< in the sensor frame
  Pose sensor_pose = Pose::Identity();  ///< map <- sensor
};

/// Yields the frames of one recording in time order. Implementations read files, bags or
/// simulators; they throw std::runtime_error naming the source and what is wrong on bad data.
class CloudSource {
 public:
  virtual ~CloudSource() = default;
  /// Fills `out` with the next frame; false at the end of the recording.
  virtual bool next(StampedCloud& out) = 0;
  /// What is being read, for messages ("folder scans/ (120 PCD clouds)").
  virtual std::string describe() const = 0;
};

}  // namespace burrow::sensor
