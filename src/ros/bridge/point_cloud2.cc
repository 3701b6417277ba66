#include "burrow/ros/bridge/point_cloud2.h"

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <optional>
#include <stdexcept>

namespace burrow::ros {
namespace {

struct CoordField {
  std::uint32_t offset = 0;
  bool is_double = false;
};

[[noreturn]] void reject(const std::string& what) {
  throw std::invalid_argument("PointCloud2: " + what);
}

// C++17 (see bag_recorder.h): no std::bit_cast or std::endian.
constexpr bool kHostBigEndian = __BYTE_ORDER__ == __ORDER_BIG_ENDIAN__;

double read_coord(const std::uint8_t* p, const CoordField& f, bool swap) {
  if (f.is_double) {
    std::uint64_t u;
    std::memcpy(&u, p + f.offset, 8);
    if (swap) u = __builtin_bswap64(u);
    double d;
    std::memcpy(&d, &u, 8);
    return d;
  }
  std::uint32_t u;
  std::memcpy(&u, p + f.offset, 4);
  if (swap) u = __builtin_bswap32(u);
  float v;
  std::memcpy(&v, &u, 4);
  return static_cast<double>(v);
}

}  // namespace

CloudConversion from_point_cloud2(const sensor_msgs::PointCloud2& msg) {
  std::optional<CoordField> coord[3];
  const char* const names[3] = {"x", "y", "z"};
  for (const auto& f : msg.fields) {
    for (int k = 0; k < 3; ++k) {
      if (f.name != names[k]) continue;
      if (coord[k]) reject(std::string("field '") + names[k] + "' appears twice");
      if (f.datatype != sensor_msgs::PointField::FLOAT32 &&
          f.datatype != sensor_msgs::PointField::FLOAT64) {
        reject(std::string("field '") + names[k] + "' has datatype " + std::to_string(f.datatype) +
               " (only float32 = 7 and float64 = 8 are supported)");
      }
      if (f.count != 1) {
        reject(std::string("field '") + names[k] + "' has count " + std::to_string(f.count) +
               " (expected 1)");
      }
      const CoordField c{f.offset, f.datatype == sensor_msgs::PointField::FLOAT64};
      const std::uint64_t end = std::uint64_t{c.offset} + (c.is_double ? 8u : 4u);
      if (end > msg.point_step) {
        reject(std::string("field '") + names[k] + "' (offset " + std::to_string(f.offset) +
               ") does not fit in point_step " + std::to_string(msg.point_step));
      }
      coord[k] = c;
    }
  }
  for (int k = 0; k < 3; ++k) {
    if (!coord[k]) reject(std::string("no field '") + names[k] + "'");
  }
  const std::uint64_t width = msg.width;
  const std::uint64_t height = msg.height;
  if (width * msg.point_step > msg.row_step) {
    reject("row_step " + std::to_string(msg.row_step) + " is less than width " +
           std::to_string(width) + " * point_step " + std::to_string(msg.point_step));
  }
  if (height * msg.row_step > msg.data.size()) {
    reject("data holds " + std::to_string(msg.data.size()) + " bytes, fewer than height " +
           std::to_string(height) + " * row_step " + std::to_string(msg.row_step));
  }
  const bool swap = (msg.is_bigendian != 0) != kHostBigEndian;

  CloudConversion out;
  out.cloud.timestamp_s = msg.header.stamp.toSec();
  out.cloud.points.reserve(static_cast<std::size_t>(width * height));
  const bool organised = height > 1 && width > 0;
  if (organised) {
    if (height > std::numeric_limits<std::uint32_t>::max() / width) {
      reject("height " + std::to_string(height) + " x width " + std::to_string(width) +
             " is too many points");
    }
    out.cloud.layout = {static_cast<std::uint32_t>(height), sensor::ScanLayout::Order::kRingMajor};
  }
  for (std::uint64_t r = 0; r < height; ++r) {
    const std::uint8_t* row = msg.data.data() + r * msg.row_step;
    for (std::uint64_t c = 0; c < width; ++c) {
      const std::uint8_t* p = row + c * msg.point_step;
      const double x = read_coord(p, *coord[0], swap);
      const double y = read_coord(p, *coord[1], swap);
      const double z = read_coord(p, *coord[2], swap);
      const Eigen::Vector3f v(static_cast<float>(x), static_cast<float>(y), static_cast<float>(z));
      if (!v.allFinite()) {
        if (!organised) {
          ++out.nonfinite_skipped;
          continue;
        }
        ++out.nonfinite_kept;
      }
      out.cloud.points.push_back(v);
    }
  }
  return out;
}

sensor_msgs::PointCloud2 to_point_cloud2(const sensor::PointCloud& cloud,
                                         const std::string& frame_id, const ::ros::Time& stamp) {
  sensor_msgs::PointCloud2 msg;
  msg.header.frame_id = frame_id;
  msg.header.stamp = stamp;
  const sensor::ScanLayout& layout = cloud.layout;
  const std::size_t n = cloud.points.size();
  const bool organised = layout.organised() && n > 0 && n % layout.beams == 0;
  msg.height = organised ? layout.beams : 1;
  msg.width = static_cast<std::uint32_t>(n / msg.height);
  const char* const names[3] = {"x", "y", "z"};
  for (std::uint32_t k = 0; k < 3; ++k) {
    sensor_msgs::PointField f;
    f.name = names[k];
    f.offset = 4 * k;
    f.datatype = sensor_msgs::PointField::FLOAT32;
    f.count = 1;
    msg.fields.push_back(f);
  }
  msg.is_bigendian = kHostBigEndian;
  msg.point_step = 12;
  msg.row_step = msg.point_step * msg.width;
  msg.data.resize(static_cast<std::size_t>(msg.row_step) * msg.height);
  bool dense = true;
  const bool firing_major = organised && layout.order == sensor::ScanLayout::Order::kFiringMajor;
  for (std::size_t k = 0; k < n; ++k) {
    // Point k of the message: ring r = k / width, firing f = k % width.
    const std::size_t from = firing_major ? (k % msg.width) * layout.beams + k / msg.width : k;
    std::memcpy(msg.data.data() + 12 * k, cloud.points[from].data(), 12);
    dense = dense && cloud.points[from].allFinite();
  }
  msg.is_dense = dense;
  return msg;
}

}  // namespace burrow::ros
