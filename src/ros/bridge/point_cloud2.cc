#include "burrow/ros/bridge/point_cloud2.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <map>
#include <optional>
#include <stdexcept>
#include <vector>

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

// An integer `ring` field: its offset and width, or none when the message has no usable one.
struct RingField {
  std::uint32_t offset = 0;
  std::uint8_t datatype = 0;
};

std::optional<RingField> ring_field(const sensor_msgs::PointCloud2& msg) {
  std::optional<RingField> ring;
  for (const auto& f : msg.fields) {
    if (f.name != "ring") continue;
    if (ring || f.count != 1) return std::nullopt;  // ambiguous: read as a plain cloud
    std::uint32_t size = 0;
    switch (f.datatype) {
      case sensor_msgs::PointField::INT8:
      case sensor_msgs::PointField::UINT8:
        size = 1;
        break;
      case sensor_msgs::PointField::INT16:
      case sensor_msgs::PointField::UINT16:
        size = 2;
        break;
      case sensor_msgs::PointField::INT32:
      case sensor_msgs::PointField::UINT32:
        size = 4;
        break;
      default:
        return std::nullopt;
    }
    if (std::uint64_t{f.offset} + size > msg.point_step) return std::nullopt;
    ring = RingField{f.offset, f.datatype};
  }
  return ring;
}

// The ring of the point at p; -1 for a negative one.
std::int64_t read_ring(const std::uint8_t* p, const RingField& f, bool swap) {
  switch (f.datatype) {
    case sensor_msgs::PointField::INT8:
      return static_cast<std::int8_t>(p[f.offset]);
    case sensor_msgs::PointField::UINT8:
      return p[f.offset];
    case sensor_msgs::PointField::INT16:
    case sensor_msgs::PointField::UINT16: {
      std::uint16_t u;
      std::memcpy(&u, p + f.offset, 2);
      if (swap) u = __builtin_bswap16(u);
      return f.datatype == sensor_msgs::PointField::INT16
                 ? std::int64_t{static_cast<std::int16_t>(u)}
                 : std::int64_t{u};
    }
    default: {
      std::uint32_t u;
      std::memcpy(&u, p + f.offset, 4);
      if (swap) u = __builtin_bswap32(u);
      return f.datatype == sensor_msgs::PointField::INT32
                 ? std::int64_t{static_cast<std::int32_t>(u)}
                 : std::int64_t{u};
    }
  }
}

// A scan in the order its firings came in, each point with its ring: organised firing-major,
// beams = the highest ring + 1, a ring missing from a firing (no return) a NaN point. A firing's
// lasers fire in one fixed order, so a firing ends where a ring comes again or one comes that
// fires earlier in that order: the order most of the fullest firings the first rule finds share,
// begun where the sensor turns between two points (ring after ring in a firing that lacks the
// next one's first rings, a firing would otherwise run on into the next;
// PointCloud2.UnorganisedMessagesWithRingsBecomeTheirFirings and
// AVelodyneScanWithRingsComesBackAsItsFirings, tests/ros_bridge). Nothing when
// the rings do not describe such a scan: a ring outside [0, kMaxRingFieldBeams), or firings less
// than half full (points in another order, ring after ring, would make one firing of each point).
constexpr std::int64_t kMaxRingFieldBeams = 1024;

std::optional<sensor::PointCloud> firings_from_rings(const std::vector<Eigen::Vector3f>& points,
                                                     const std::vector<std::int64_t>& rings) {
  std::int64_t top = -1;
  for (const std::int64_t r : rings) {
    if (r < 0 || r >= kMaxRingFieldBeams) return std::nullopt;
    top = std::max(top, r);
  }
  if (top < 0) return std::nullopt;
  const auto beams = static_cast<std::size_t>(top + 1);
  constexpr std::uint32_t kNone = std::numeric_limits<std::uint32_t>::max();
  // First rule alone. Of the fullest firings it finds, the order most of them share gives each
  // of its rings its place in the firing order: a firing that lacks the next one's first rings
  // runs on into it, but such a run seldom repeats itself.
  std::vector<std::uint32_t> last(beams, kNone);
  std::vector<std::pair<std::size_t, std::size_t>> groups;  // first point, size
  std::size_t begin = 0;
  std::uint32_t f = 0;
  for (std::size_t k = 0; k <= points.size(); ++k) {
    if (k == points.size() || (k > 0 && last[static_cast<std::size_t>(rings[k])] == f)) {
      groups.emplace_back(begin, k - begin);
      begin = k;
      ++f;
    }
    if (k < points.size()) last[static_cast<std::size_t>(rings[k])] = f;
  }
  std::size_t fullest = 0;
  for (const auto& g : groups) fullest = std::max(fullest, g.second);
  std::map<std::vector<std::int64_t>, std::size_t> orders;
  for (const auto& g : groups) {
    if (g.second != fullest) continue;
    const auto from = rings.begin() + static_cast<std::ptrdiff_t>(g.first);
    ++orders[std::vector<std::int64_t>(from, from + static_cast<std::ptrdiff_t>(g.second))];
  }
  const std::vector<std::int64_t>* order = nullptr;
  std::size_t votes = 0;
  for (const auto& [o, n] : orders) {
    if (n > votes) {
      order = &o;
      votes = n;
    }
  }
  // That order is known up to where a firing begins in it (any rotation of it is another run's
  // order). The sensor turns between firings, not within one: where a firing begins, the step
  // from the point before (the ring just before in the order, in the firing before) turns
  // farthest about the sensor's axis. Each point to the next of the ring after it: the sine of
  // the turn, added up per ring.
  std::vector<std::uint32_t> place(beams, kNone);
  const std::size_t cycle = order != nullptr ? order->size() : 0;
  for (std::size_t k = 0; k < cycle; ++k) {
    place[static_cast<std::size_t>((*order)[k])] = static_cast<std::uint32_t>(k);
  }
  std::vector<double> turn(cycle, 0.0);
  std::vector<std::size_t> steps(cycle, 0);
  for (std::size_t k = 1; k < points.size(); ++k) {
    const std::uint32_t a = place[static_cast<std::size_t>(rings[k - 1])];
    const std::uint32_t b = place[static_cast<std::size_t>(rings[k])];
    if (a == kNone || b == kNone || (a + 1) % cycle != b) continue;
    const Eigen::Vector3f& p = points[k - 1];
    const Eigen::Vector3f& q = points[k];
    const double norms = std::sqrt((double{p.x()} * p.x() + double{p.y()} * p.y()) *
                                   (double{q.x()} * q.x() + double{q.y()} * q.y()));
    if (!(norms > 0.0)) continue;  // NaN or on the axis
    turn[b] += std::abs(double{p.x()} * q.y() - double{p.y()} * q.x()) / norms;
    ++steps[b];
  }
  std::size_t first = 0;
  double widest = -1.0;
  for (std::size_t k = 0; k < cycle; ++k) {
    const double mean = steps[k] > 0 ? turn[k] / static_cast<double>(steps[k]) : 0.0;
    if (mean > widest) {
      widest = mean;
      first = k;
    }
  }
  for (std::uint32_t& pl : place) {
    if (pl != kNone) pl = static_cast<std::uint32_t>((pl + cycle - first) % cycle);
  }
  // Both rules.
  std::vector<std::uint32_t> firing(points.size());
  std::fill(last.begin(), last.end(), kNone);
  f = 0;
  std::uint32_t latest_place = 0;  // of the current firing's points, the latest in the order
  for (std::size_t k = 0; k < points.size(); ++k) {
    const auto r = static_cast<std::size_t>(rings[k]);
    if (k > 0 && (last[r] == f || (place[r] != kNone && place[r] < latest_place))) {
      ++f;
      latest_place = 0;
    }
    last[r] = f;
    if (place[r] != kNone) latest_place = std::max(latest_place, place[r]);
    firing[k] = f;
  }
  const std::size_t firings = points.empty() ? 0 : std::size_t{f} + 1;
  if (2 * points.size() < firings * beams) return std::nullopt;
  sensor::PointCloud cloud;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  cloud.points.assign(firings * beams, Eigen::Vector3f(nan, nan, nan));
  for (std::size_t k = 0; k < points.size(); ++k) {
    cloud.points[firing[k] * beams + static_cast<std::size_t>(rings[k])] = points[k];
  }
  cloud.layout = {static_cast<std::uint32_t>(beams), sensor::ScanLayout::Order::kFiringMajor};
  return cloud;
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
  // An unorganised scan whose points carry their ring (as the Velodyne drivers and others
  // publish): its firings rebuilt from the rings.
  const std::optional<RingField> ring = organised ? std::nullopt : ring_field(msg);
  std::vector<std::int64_t> rings;
  if (ring) rings.reserve(static_cast<std::size_t>(width));
  for (std::uint64_t r = 0; r < height; ++r) {
    const std::uint8_t* row = msg.data.data() + r * msg.row_step;
    for (std::uint64_t c = 0; c < width; ++c) {
      const std::uint8_t* p = row + c * msg.point_step;
      const double x = read_coord(p, *coord[0], swap);
      const double y = read_coord(p, *coord[1], swap);
      const double z = read_coord(p, *coord[2], swap);
      const Eigen::Vector3f v(static_cast<float>(x), static_cast<float>(y), static_cast<float>(z));
      if (ring) {
        // Kept with its ring until the firings are known (dropped below when they are not).
        out.cloud.points.push_back(v);
        rings.push_back(read_ring(p, *ring, swap));
        if (!v.allFinite()) ++out.nonfinite_kept;
        continue;
      }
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
  if (ring) {
    if (auto scan = firings_from_rings(out.cloud.points, rings)) {
      out.returns_filled = scan->points.size() - out.cloud.points.size();
      scan->timestamp_s = out.cloud.timestamp_s;
      out.cloud = std::move(*scan);
      out.firings_from_rings = true;
    } else {
      auto& points = out.cloud.points;
      points.erase(std::remove_if(points.begin(), points.end(),
                                  [](const Eigen::Vector3f& v) { return !v.allFinite(); }),
                   points.end());
      out.nonfinite_skipped = out.nonfinite_kept;
      out.nonfinite_kept = 0;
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
