// Fuzz target: the point-cloud file parsers (recording::parse_pcd, parse_ply, parse_xyz). The
// first byte picks the parser, the rest is the file. An accepted cloud's points are all read.

#include <cstdlib>
#include <span>

#include "burrow/io/npy.h"
#include "burrow/recording/cloud_files.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace burrow;
  if (size == 0) return 0;
  const std::span<const std::uint8_t> bytes(data + 1, size - 1);
  try {
    sensor::PointCloud cloud;
    switch (data[0] % 3) {
      case 0:
        cloud = recording::parse_pcd(bytes, "fuzz.pcd");
        break;
      case 1:
        cloud = recording::parse_ply(bytes, "fuzz.ply");
        break;
      default:
        cloud = recording::parse_xyz(bytes, "fuzz.xyz");
        break;
    }
    double sum = 0.0;
    for (const auto& p : cloud.points) sum += static_cast<double>(p.x());
    (void)sum;
  } catch (const io::FormatError&) {
  }
  return 0;
}
