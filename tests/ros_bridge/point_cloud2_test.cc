// PointCloud2 conversion against hand-built messages: the bytes are laid out here, independently
// of to_point_cloud2, for each layout a driver may send.
#include "burrow/ros/bridge/point_cloud2.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>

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
