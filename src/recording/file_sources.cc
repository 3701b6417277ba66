#include "burrow/recording/file_sources.h"

#include <algorithm>

#include "burrow/io/npy.h"
#include "burrow/recording/cloud_files.h"

namespace burrow::recording {

CloudFolderSource::CloudFolderSource(std::filesystem::path folder,
                                     const std::filesystem::path& poses_file)
    : folder_(std::move(folder)) {
  std::error_code ec;
  if (!std::filesystem::is_directory(folder_, ec)) {
    throw io::FormatError(folder_.string() + ": not a folder");
  }
  entries_ = parse_poses(read_file_bytes(poses_file), poses_file.string());
  if (entries_.empty()) throw io::FormatError(poses_file.string() + ": no poses in the file");
  for (const auto& e : entries_) {
    const auto path = folder_ / e.file;
    const std::string where = poses_file.string() + ": line " + std::to_string(e.line) + ": ";
    if (!cloud_format_of(path)) {
      throw io::FormatError(where + e.file +
                            ": unknown cloud file extension (expected .pcd, .ply, .xyz, .txt "
                            "or .dat)");
    }
    if (!std::filesystem::is_regular_file(path, ec)) {
      throw io::FormatError(where + "no cloud file " + path.string());
    }
  }
}

bool CloudFolderSource::next(sensor::StampedCloud& out) {
  if (next_ >= entries_.size()) return false;
  const std::size_t k = next_++;
  out.points = read_cloud_file(folder_ / entries_[k].file);
  out.stamp_s = static_cast<double>(k);
  out.points.timestamp_s = out.stamp_s;
  out.sensor_pose = entries_[k].pose;
  return true;
}

std::string CloudFolderSource::describe() const {
  return "folder " + folder_.string() + " (" + std::to_string(entries_.size()) + " clouds)";
}

namespace {
constexpr std::string_view kDepthSuffix = ".depth.png";

std::filesystem::path pose_file_of(const std::filesystem::path& depth) {
  std::string name = depth.filename().string();
  name.resize(name.size() - kDepthSuffix.size());
  return depth.parent_path() / (name + ".pose.txt");
}
}  // namespace

DepthFolderSource::DepthFolderSource(std::filesystem::path folder,
                                     const DepthConversion& conversion)
    : folder_(std::move(folder)), conversion_(conversion) {
  std::error_code ec;
  if (!std::filesystem::is_directory(folder_, ec)) {
    throw io::FormatError(folder_.string() + ": not a folder");
  }
  const auto intrinsics = folder_ / "camera-intrinsics.txt";
  if (!std::filesystem::exists(intrinsics, ec)) {
    throw io::FormatError(folder_.string() + ": no camera-intrinsics.txt");
  }
  intrinsics_ = parse_intrinsics(read_file_bytes(intrinsics), intrinsics.string());
  for (const auto& entry : std::filesystem::directory_iterator(folder_)) {
    const std::string name = entry.path().filename().string();
    if (name.size() > kDepthSuffix.size() && name.starts_with("frame-") &&
        name.ends_with(kDepthSuffix)) {
      if (!std::filesystem::exists(pose_file_of(entry.path()), ec)) {
        throw io::FormatError(entry.path().string() + ": no pose file " +
                              pose_file_of(entry.path()).string());
      }
      depth_files_.push_back(entry.path());
    }
  }
  if (depth_files_.empty()) {
    throw io::FormatError(folder_.string() + ": no frame-*.depth.png depth images");
  }
  std::sort(depth_files_.begin(), depth_files_.end());
  // Checked now rather than at the first frame.
  (void)depth_to_cloud(io::Gray16Image{}, intrinsics_, conversion_);
}

bool DepthFolderSource::next(sensor::StampedCloud& out) {
  if (next_ >= depth_files_.size()) return false;
  const std::size_t k = next_++;
  const auto& depth_file = depth_files_[k];
  const auto pose_file = pose_file_of(depth_file);
  out.sensor_pose = parse_pose_matrix(read_file_bytes(pose_file), pose_file.string());
  const io::Gray16Image depth = io::read_png_gray16(depth_file);
  if (depth.bit_depth != 16) {
    throw io::FormatError(depth_file.string() + ": " + std::to_string(depth.bit_depth) +
                          "-bit image, depth images are 16-bit");
  }
  out.points = depth_to_cloud(depth, intrinsics_, conversion_);
  out.stamp_s = static_cast<double>(k);
  out.points.timestamp_s = out.stamp_s;
  return true;
}

std::string DepthFolderSource::describe() const {
  return "depth folder " + folder_.string() + " (" + std::to_string(depth_files_.size()) +
         " frames)";
}

std::optional<sensor::Pose> up_axis_rotation(std::string_view up) {
  if (!up.empty() && up.front() != '+' && up.front() != '-') {
    if (up.size() != 1) return std::nullopt;
  }
  const bool minus = !up.empty() && up.front() == '-';
  if (!up.empty() && (up.front() == '+' || up.front() == '-')) up.remove_prefix(1);
  if (up.size() != 1) return std::nullopt;
  // Columns: where the recording's x, y, z axes go in the map.
  Eigen::Matrix3d r;
  switch (up.front()) {
    case 'x':  // x -> z, y -> y, z -> -x (rotation about y by -90 degrees)
      r << 0, 0, -1, 0, 1, 0, 1, 0, 0;
      break;
    case 'y':  // y -> z, z -> -y, x -> x (rotation about x by +90 degrees)
      r << 1, 0, 0, 0, 0, -1, 0, 1, 0;
      break;
    case 'z':
      r.setIdentity();
      break;
    default:
      return std::nullopt;
  }
  // The opposite axis up: half a turn about the map's x axis on top.
  if (minus) r = Eigen::Vector3d(1, -1, -1).asDiagonal() * r;
  sensor::Pose p = sensor::Pose::Identity();
  p.linear() = r;
  return p;
}

}  // namespace burrow::recording
