// PointCloud2 conversion against hand-built messages: the bytes are laid out here, independently
// of to_point_cloud2, for each layout a driver may send.
#include "burrow/ros/bridge/point_cloud2.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <stdexcept>
#include <vector>

namespace burrow::ros {
namespace {

sensor_msgs::PointField field(const std::string& name, std::uint32_t offset, std::uint8_t type,
                              std::uint32_t count = 1) {
  sensor_msgs::PointField f;
  f.name = name;
  f.offset = offset;
  f.datatype = type;
  f.count = count;
  return f;
}

template <class T>
void put(std::vector<std::uint8_t>& data, std::size_t at, T v, bool big_endian) {
  std::uint8_t b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  if (big_endian) std::reverse(b, b + sizeof(T));
  std::memcpy(data.data() + at, b, sizeof(T));
}

const std::vector<Eigen::Vector3d> kPoints = {
    {1.5, -2.25, 0.125}, {0.0, 0.0, 0.0}, {-7.0, 3.0, 12.5}, {1e-3, 2e3, -4.75}};

// float64 x, y, z in the order z, x, y, after an 8-byte intensity, point_step 40, rows padded.
sensor_msgs::PointCloud2 odd_layout(bool big_endian) {
  sensor_msgs::PointCloud2 m;
  m.height = 2;
  m.width = 2;
  m.point_step = 40;
  m.row_step = 2 * 40 + 6;  // padding at the end of each row
  m.is_bigendian = big_endian;
  m.fields = {field("intensity", 0, sensor_msgs::PointField::FLOAT64),
              field("z", 8, sensor_msgs::PointField::FLOAT64),
              field("x", 16, sensor_msgs::PointField::FLOAT64),
              field("y", 24, sensor_msgs::PointField::FLOAT64),
              field("ring", 32, sensor_msgs::PointField::UINT16)};
  m.data.assign(m.row_step * m.height, 0xAB);
  for (std::size_t k = 0; k < kPoints.size(); ++k) {
    const std::size_t base = (k / 2) * m.row_step + (k % 2) * m.point_step;
    put(m.data, base + 0, 99.0, big_endian);
    put(m.data, base + 8, kPoints[k].z(), big_endian);
    put(m.data, base + 16, kPoints[k].x(), big_endian);
    put(m.data, base + 24, kPoints[k].y(), big_endian);
  }
  return m;
}

TEST(PointCloud2, RoundTripIsExact) {
  sensor::PointCloud cloud;
  cloud.points = {{1.0f, 2.0f, 3.0f}, {-0.1f, 1e-7f, 5e6f}, {0.3f, -0.7f, 0.0f}};
  const auto msg = to_point_cloud2(cloud, "sensor", ::ros::Time(1000, 500));
  EXPECT_EQ(msg.header.frame_id, "sensor");
  EXPECT_EQ(msg.width, 3u);
  EXPECT_EQ(msg.height, 1u);
  EXPECT_TRUE(msg.is_dense);
  const CloudConversion back = from_point_cloud2(msg);
  EXPECT_EQ(back.nonfinite_skipped, 0u);
  ASSERT_EQ(back.cloud.points.size(), cloud.points.size());
  for (std::size_t k = 0; k < cloud.points.size(); ++k) {
    EXPECT_EQ(back.cloud.points[k], cloud.points[k]);
  }
  EXPECT_DOUBLE_EQ(back.cloud.timestamp_s, 1000.0000005);
}

TEST(PointCloud2, ReadsFloat64AnyOffsetsPaddedRowsBothByteOrders) {
  for (bool big : {false, true}) {
    const CloudConversion c = from_point_cloud2(odd_layout(big));
    ASSERT_EQ(c.cloud.points.size(), kPoints.size()) << "big endian " << big;
    for (std::size_t k = 0; k < kPoints.size(); ++k) {
      EXPECT_EQ(c.cloud.points[k], kPoints[k].cast<float>()) << k << " big endian " << big;
    }
  }
}

TEST(PointCloud2, SkipsAndCountsNonFinitePoints) {
  sensor::PointCloud cloud;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  cloud.points = {{1, 2, 3}, {nan, 0, 0}, {4, 5, 6}, {0, 0, inf}, {0, nan, nan}};
  const auto msg = to_point_cloud2(cloud, "s", ::ros::Time(1));
  EXPECT_FALSE(msg.is_dense);
  const CloudConversion c = from_point_cloud2(msg);
  EXPECT_EQ(c.nonfinite_skipped, 3u);
  ASSERT_EQ(c.cloud.points.size(), 2u);
  EXPECT_EQ(c.cloud.points[0], Eigen::Vector3f(1, 2, 3));
  EXPECT_EQ(c.cloud.points[1], Eigen::Vector3f(4, 5, 6));
}

// An organised message (height above 1) keeps every point, NaN ones in their place, row after
// row, and says it is organised: a ring a row.
TEST(PointCloud2, OrganisedMessagesKeepEveryPointAndTheirLayout) {
  sensor_msgs::PointCloud2 m;
  m.height = 2;
  m.width = 3;
  m.point_step = 12;
  m.row_step = 36;
  m.fields = {field("x", 0, sensor_msgs::PointField::FLOAT32),
              field("y", 4, sensor_msgs::PointField::FLOAT32),
              field("z", 8, sensor_msgs::PointField::FLOAT32)};
  m.data.assign(72, 0);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float v[6][3] = {{1, 2, 3}, {nan, 0, 0}, {4, 5, 6}, {7, 8, 9}, {0, 0, nan}, {1, 1, 1}};
  for (std::size_t k = 0; k < 6; ++k) {
    for (std::size_t a = 0; a < 3; ++a) put(m.data, 12 * k + 4 * a, v[k][a], false);
  }
  const CloudConversion c = from_point_cloud2(m);
  EXPECT_EQ(c.cloud.layout, (sensor::ScanLayout{2, sensor::ScanLayout::Order::kRingMajor}));
  EXPECT_EQ(c.nonfinite_skipped, 0u);
  EXPECT_EQ(c.nonfinite_kept, 2u);
  ASSERT_EQ(c.cloud.points.size(), 6u);
  for (std::size_t k = 0; k < 6; ++k) {
    for (std::size_t a = 0; a < 3; ++a) {
      if (std::isnan(v[k][a])) {
        EXPECT_TRUE(std::isnan(c.cloud.points[k][static_cast<int>(a)])) << k;
      } else {
        EXPECT_EQ(c.cloud.points[k][static_cast<int>(a)], v[k][a]) << k;
      }
    }
  }
}

// An organised scan is written a ring a row: firing-major points are transposed, ring-major ones
// kept; a cloud whose size its layout cannot hold is written as one row.
TEST(PointCloud2, OrganisedScansAreWrittenARingARow) {
  sensor::PointCloud firing_major;
  firing_major.layout = {2, sensor::ScanLayout::Order::kFiringMajor};
  for (int k = 0; k < 6; ++k) firing_major.points.emplace_back(static_cast<float>(k), 0.0f, 1.0f);
  const auto msg = to_point_cloud2(firing_major, "s", ::ros::Time(1));
  EXPECT_EQ(msg.height, 2u);
  EXPECT_EQ(msg.width, 3u);
  EXPECT_EQ(msg.row_step, 36u);
  const CloudConversion c = from_point_cloud2(msg);
  EXPECT_EQ(c.cloud.layout, (sensor::ScanLayout{2, sensor::ScanLayout::Order::kRingMajor}));
  // Beam b of firing f: point f * 2 + b firing-major, b * 3 + f ring-major.
  const float ring_major_x[6] = {0, 2, 4, 1, 3, 5};
  ASSERT_EQ(c.cloud.points.size(), 6u);
  for (std::size_t k = 0; k < 6; ++k) EXPECT_EQ(c.cloud.points[k].x(), ring_major_x[k]) << k;
  const auto again = to_point_cloud2(c.cloud, "s", ::ros::Time(1));
  EXPECT_EQ(again.data, msg.data);
  sensor::PointCloud odd = firing_major;
  odd.points.pop_back();  // 5 points, not a multiple of 2 beams
  const auto row = to_point_cloud2(odd, "s", ::ros::Time(1));
  EXPECT_EQ(row.height, 1u);
  EXPECT_EQ(row.width, 5u);
}

// An unorganised message whose points carry their ring, x y z float32 then a uint16 ring:
// `rings[k]` of point k, which is `points[k]`.
sensor_msgs::PointCloud2 with_rings(const std::vector<Eigen::Vector3f>& points,
                                    const std::vector<int>& rings, bool big_endian,
                                    std::uint8_t ring_type = sensor_msgs::PointField::UINT16) {
  sensor_msgs::PointCloud2 m;
  m.height = 1;
  m.width = static_cast<std::uint32_t>(points.size());
  m.point_step = 20;
  m.row_step = m.point_step * m.width;
  m.is_bigendian = big_endian;
  m.fields = {field("x", 0, sensor_msgs::PointField::FLOAT32),
              field("y", 4, sensor_msgs::PointField::FLOAT32),
              field("z", 8, sensor_msgs::PointField::FLOAT32),
              field("intensity", 12, sensor_msgs::PointField::FLOAT32),
              field("ring", 16, ring_type)};
  m.data.assign(m.row_step, 0);
  for (std::size_t k = 0; k < points.size(); ++k) {
    for (int a = 0; a < 3; ++a) put(m.data, 20 * k + 4 * a, points[k][a], big_endian);
    if (ring_type == sensor_msgs::PointField::UINT16) {
      put(m.data, 20 * k + 16, static_cast<std::uint16_t>(rings[k]), big_endian);
    } else {
      put(m.data, 20 * k + 16, static_cast<float>(rings[k]), big_endian);
    }
  }
  return m;
}

// Velodyne-style: each firing's points in the order its lasers fire (rings 0, 2, 1, 3 here, not
// ring order), returns missing from a firing, one point without a return kept as NaN. The
// firings come back firing-major, each ring in its place, NaN where a ring did not return.
// Firing 1 lacks rings 0 and 2, the first two of the next firing: that one begins where its ring
// 0 fires earlier in the order than firing 1's last point, ring 3.
TEST(PointCloud2, UnorganisedMessagesWithRingsBecomeTheirFirings) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  // Firing f at azimuth 0.1 f rad, ring r at range 5 + r, height 0.1 r.
  const auto at = [](int f, int r) {
    const double az = 0.1 * f;
    return Eigen::Vector3d((5.0 + r) * std::cos(az), (5.0 + r) * std::sin(az), 0.1 * r)
        .cast<float>()
        .eval();
  };
  const std::vector<Eigen::Vector3f> points = {
      at(0, 0), at(0, 2), at(0, 1),        at(0, 3),  // firing 0
      at(1, 1), at(1, 3),                             // firing 1: rings 0, 2 missing
      at(2, 0), at(2, 2), {nan, nan, nan}, at(2, 3)};
  const std::vector<int> rings = {0, 2, 1, 3, 1, 3, 0, 2, 1, 3};
  for (const bool big_endian : {false, true}) {
    const CloudConversion c = from_point_cloud2(with_rings(points, rings, big_endian));
    EXPECT_TRUE(c.firings_from_rings);
    EXPECT_EQ(c.cloud.layout, (sensor::ScanLayout{4, sensor::ScanLayout::Order::kFiringMajor}));
    EXPECT_EQ(c.nonfinite_skipped, 0u);
    EXPECT_EQ(c.nonfinite_kept, 1u);  // the message's NaN point
    EXPECT_EQ(c.returns_filled, 2u);  // firing 1's rings 0 and 2
    ASSERT_EQ(c.cloud.points.size(), 12u);
    for (int f = 0; f < 3; ++f) {
      for (int r = 0; r < 4; ++r) {
        const Eigen::Vector3f& p = c.cloud.points[static_cast<std::size_t>(f * 4 + r)];
        if ((f == 1 && (r == 0 || r == 2)) || (f == 2 && r == 1)) {
          EXPECT_FALSE(p.allFinite()) << f << " " << r;
        } else {
          EXPECT_EQ(p, at(f, r)) << f << " " << r;
        }
      }
    }
  }
}

// A VLP-16-sized scan in its lasers' firing order (rings 0, 8, 1, 9, ...), each firing's points
// at its azimuth, a random fifth of the returns missing: read back, it is the organised
// firing-major scan with NaN in their place, so the lidar's free-space test takes the same
// firings as on the driver's organised cloud.
TEST(PointCloud2, AVelodyneScanWithRingsComesBackAsItsFirings) {
  constexpr std::uint32_t kBeams = 16, kFirings = 1800;
  std::vector<std::uint32_t> firing_order;
  for (std::uint32_t l = 0; l < kBeams; ++l) firing_order.push_back(l % 2 == 0 ? l / 2 : 8 + l / 2);
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(-10.0f, 10.0f);
  std::bernoulli_distribution missing(0.2);
  std::vector<Eigen::Vector3f> organised(kBeams * kFirings), points;
  std::vector<int> rings;
  for (std::uint32_t f = 0; f < kFirings; ++f) {
    for (const std::uint32_t b : firing_order) {
      Eigen::Vector3f& p = organised[f * kBeams + b];
      if (missing(rng)) {
        p.setConstant(std::numeric_limits<float>::quiet_NaN());
        continue;
      }
      const double az = 2.0 * 3.14159265358979 * f / kFirings, range = 12.0 + u(rng);
      p = Eigen::Vector3d(range * std::cos(az), range * std::sin(az), 0.1 * u(rng)).cast<float>();
      points.push_back(p);
      rings.push_back(static_cast<int>(b));
    }
  }
  const CloudConversion c = from_point_cloud2(with_rings(points, rings, false));
  ASSERT_TRUE(c.firings_from_rings);
  EXPECT_EQ(c.cloud.layout, (sensor::ScanLayout{kBeams, sensor::ScanLayout::Order::kFiringMajor}));
  EXPECT_EQ(c.returns_filled, organised.size() - points.size());
  ASSERT_EQ(c.cloud.points.size(), organised.size());
  for (std::size_t q = 0; q < organised.size(); ++q) {
    if (organised[q].allFinite()) {
      ASSERT_EQ(c.cloud.points[q], organised[q]) << q;
    } else {
      ASSERT_FALSE(c.cloud.points[q].allFinite()) << q;
    }
  }
}

// Rings that do not describe firings in order leave a plain cloud, its finite points in message
// order: ring after ring (each point would start a firing), a ring beyond 1024, a float ring.
TEST(PointCloud2, RingsThatDescribeNoFiringsLeaveAPlainCloud) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  std::vector<Eigen::Vector3f> points;
  std::vector<int> ring_major;
  for (int r = 0; r < 4; ++r) {
    for (int f = 0; f < 3; ++f) {
      points.emplace_back(static_cast<float>(f), static_cast<float>(r), 1.0f);
      ring_major.push_back(r);
    }
  }
  points[5] = Eigen::Vector3f(nan, 0.0f, 0.0f);
  std::vector<int> too_high = ring_major;
  too_high[3] = 1024;
  for (const auto& m : {with_rings(points, ring_major, false), with_rings(points, too_high, false),
                        with_rings(points, ring_major, false, sensor_msgs::PointField::FLOAT32)}) {
    const CloudConversion c = from_point_cloud2(m);
    EXPECT_FALSE(c.firings_from_rings);
    EXPECT_FALSE(c.cloud.layout.organised());
    EXPECT_EQ(c.nonfinite_skipped, 1u);
    EXPECT_EQ(c.nonfinite_kept, 0u);
    ASSERT_EQ(c.cloud.points.size(), 11u);
    for (std::size_t k = 0, q = 0; k < points.size(); ++k) {
      if (k == 5) continue;
      EXPECT_EQ(c.cloud.points[q++], points[k]) << k;
    }
  }
}

TEST(PointCloud2, EmptyCloudIsFine) {
  const auto msg = to_point_cloud2(sensor::PointCloud{}, "s", ::ros::Time(1));
  EXPECT_TRUE(from_point_cloud2(msg).cloud.points.empty());
}

void expect_rejected(const sensor_msgs::PointCloud2& m, const std::string& says) {
  try {
    from_point_cloud2(m);
    ADD_FAILURE() << "accepted a message that should say: " << says;
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(says), std::string::npos) << e.what();
  }
}

TEST(PointCloud2, RejectsMalformedMessages) {
  const auto good = odd_layout(false);
  ASSERT_NO_THROW(from_point_cloud2(good));
  {
    auto m = good;
    m.fields.erase(m.fields.begin() + 3);  // y
    expect_rejected(m, "no field 'y'");
  }
  {
    auto m = good;
    m.fields.push_back(field("x", 0, sensor_msgs::PointField::FLOAT64));
    expect_rejected(m, "appears twice");
  }
  {
    auto m = good;
    m.fields[2].datatype = sensor_msgs::PointField::INT32;
    expect_rejected(m, "datatype 5");
  }
  {
    auto m = good;
    m.fields[2].count = 3;
    expect_rejected(m, "count 3");
  }
  {
    auto m = good;
    m.fields[3].offset = 36;  // 36 + 8 > point_step 40
    expect_rejected(m, "does not fit in point_step");
  }
  {
    auto m = good;
    m.row_step = 79;  // < width * point_step
    expect_rejected(m, "row_step 79");
  }
  {
    auto m = good;
    m.data.resize(m.data.size() - 1);
    expect_rejected(m, "fewer than height");
  }
  {
    auto m = good;
    m.width = 0xFFFFFFFFu;  // a huge claim with little data: never read past the end
    m.row_step = 0xFFFFFFFFu;
    expect_rejected(m, "PointCloud2:");
  }
}

}  // namespace
}  // namespace burrow::ros
