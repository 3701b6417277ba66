#pragma once

// Recorded streams read from files, as sensor::CloudSource: what `burrow map` maps offline.
// Each frame's stamp is its index (0, 1, 2 ...): these layouts carry no time. When next() throws
// (a file of one frame is missing or malformed: io::FormatError naming it) the source has
// already moved on, so a caller that wants to skip bad frames calls next() again.

#include <cstddef>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "burrow/recording/depth_images.h"
#include "burrow/recording/poses_file.h"
#include "burrow/sensor/stamped_cloud.h"

namespace burrow::recording {

/// A folder of PCD, PLY or x y z clouds and a poses file naming them (poses_file.h); the clouds
/// are read in the poses file's order. The constructor reads and checks the poses file (throws
/// io::FormatError naming it) and checks that every cloud it names exists with a known
/// extension, so that a wrong folder is reported before any mapping.
class CloudFolderSource final : public sensor::CloudSource {
 public:
  CloudFolderSource(std::filesystem::path folder, const std::filesystem::path& poses_file);
  bool next(sensor::StampedCloud& out) override;
  std::string describe() const override;
  std::size_t frames() const { return entries_.size(); }

 private:
  std::filesystem::path folder_;
  std::vector<PoseEntry> entries_;
  std::size_t next_ = 0;
};

/// The 3DMatch layout: camera-intrinsics.txt, frame-NNNNNN.depth.png (16-bit grey) and
/// frame-NNNNNN.pose.txt (4x4 camera-to-world) per frame, frames in name order. The constructor
/// reads the intrinsics and lists the frames (throws io::FormatError when the intrinsics are
/// missing or malformed, a depth image has no pose file, or there is no frame at all).
class DepthFolderSource final : public sensor::CloudSource {
 public:
  DepthFolderSource(std::filesystem::path folder, const DepthConversion& conversion = {});
  bool next(sensor::StampedCloud& out) override;
  std::string describe() const override;
  std::size_t frames() const { return depth_files_.size(); }
  const PinholeIntrinsics& intrinsics() const { return intrinsics_; }

 private:
  std::filesystem::path folder_;
  DepthConversion conversion_;
  PinholeIntrinsics intrinsics_;
  std::vector<std::filesystem::path> depth_files_;
  std::size_t next_ = 0;
};

/// The rotation that makes the recording's up axis the map's +z: "+z" (the identity), "-z",
/// "+x", "-x", "+y", "-y" ("x" is "+x"). Nothing for any other text.
std::optional<sensor::Pose> up_axis_rotation(std::string_view up);

/// Another source's frames with every sensor pose premultiplied by `world` (map <- recording
/// frame), e.g. up_axis_rotation("+y") for a dataset whose world frame has y up.
class ReframedSource final : public sensor::CloudSource {
 public:
  ReframedSource(std::unique_ptr<sensor::CloudSource> inner, const sensor::Pose& world)
      : inner_(std::move(inner)), world_(world) {}
  bool next(sensor::StampedCloud& out) override {
    if (!inner_->next(out)) return false;
    out.sensor_pose = world_ * out.sensor_pose;
    return true;
  }
  std::string describe() const override { return inner_->describe(); }

 private:
  std::unique_ptr<sensor::CloudSource> inner_;
  sensor::Pose world_;
};

}  // namespace burrow::recording
