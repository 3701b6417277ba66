#pragma once

// A rosbag as a sensor::CloudSource: the PointCloud2 messages of one topic, in bag order, each
// with the sensor pose map -> cloud frame looked up in the bag's own tf (/tf and /tf_static, all
// of it loaded into a tf2::BufferCore first) at the cloud's stamp. A cloud whose transform the
// bag does not give (no path between the frames, or the stamp outside the recorded tf) is
// dropped and counted: never fused with a guessed pose. (No ROS header here: see
// bag_recorder.h.)

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>

#include "burrow/sensor/stamped_cloud.h"

namespace burrow::ros {

struct BagSourceOptions {
  std::string cloud_topic = "/points";
  std::string map_frame = "map";
};

class BagCloudSource final : public sensor::CloudSource {
 public:
  // Opens the bag and reads its tf. Throws std::runtime_error naming the file when the bag
  // cannot be read, has no messages on the cloud topic, or that topic is not PointCloud2. The
  // bag's layout is checked before librosbag reads it (bag_format.h): a bag whose lengths or
  // offsets point outside it is refused, as is any other version than 2.0 and an encrypted one.
  explicit BagCloudSource(const std::filesystem::path& path, BagSourceOptions options = {});
  ~BagCloudSource() override;

  // Throws std::runtime_error naming the bag and the message for a malformed PointCloud2 (its
  // lengths and counts are checked before it is deserialised), and naming the bag for whatever
  // else librosbag cannot read.
  bool next(sensor::StampedCloud& out) override;
  std::string describe() const override;

  std::int64_t clouds_in_bag() const { return clouds_in_bag_; }
  std::int64_t clouds_read() const { return read_; }
  std::int64_t dropped_without_tf() const { return dropped_without_tf_; }
  std::int64_t nonfinite_points_skipped() const { return nonfinite_skipped_; }

 private:
  struct Reader;
  std::filesystem::path path_;
  BagSourceOptions options_;
  std::unique_ptr<Reader> reader_;
  std::int64_t clouds_in_bag_ = 0;
  std::int64_t read_ = 0;
  std::int64_t dropped_without_tf_ = 0;
  std::int64_t nonfinite_skipped_ = 0;
};

}  // namespace burrow::ros
