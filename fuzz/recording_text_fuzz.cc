// Fuzz target: the text formats of recordings (recording::parse_poses, parse_intrinsics,
// parse_pose_matrix). The first byte picks the parser. An accepted pose must be a rigid
// transform (finite, rotation orthonormal).

#include <cmath>
#include <cstdlib>
#include <span>

#include "burrow/io/npy.h"
#include "burrow/recording/depth_images.h"
#include "burrow/recording/poses_file.h"

namespace {

void require_rigid(const burrow::sensor::Pose& p) {
  const Eigen::Matrix3d r = p.rotation();
  if (!p.matrix().allFinite()) std::abort();
  if (!(r.transpose() * r).isApprox(Eigen::Matrix3d::Identity(), 1e-6)) std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace burrow;
  if (size == 0) return 0;
  const std::span<const std::uint8_t> bytes(data + 1, size - 1);
  try {
    switch (data[0] % 3) {
      case 0:
        for (const auto& e : recording::parse_poses(bytes, "poses.txt")) require_rigid(e.pose);
        break;
      case 1: {
        const recording::PinholeIntrinsics k = recording::parse_intrinsics(bytes, "k.txt");
        if (!(k.fx > 0.0 && k.fy > 0.0)) std::abort();
        break;
      }
      default:
        require_rigid(recording::parse_pose_matrix(bytes, "pose.txt"));
        break;
    }
  } catch (const io::FormatError&) {
  }
  return 0;
}
