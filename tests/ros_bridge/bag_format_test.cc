// The checks made before librosbag reads a bag (bag_format.h), on bags written with rosbag and
// then damaged where the bag format 2.0 puts the field (http://wiki.ros.org/Bags/Format/2.0):
// each damage is one librosbag would otherwise follow outside the file or allocate for, as the
// fuzzer found (fuzz/regressions/bag_fuzz/).
#include "burrow/ros/bridge/bag_format.h"

#include <gtest/gtest.h>
#include <ros/serialization.h>
#include <rosbag/bag.h>
#include <sensor_msgs/PointCloud2.h>
#include <tf2_msgs/TFMessage.h>
#include <unistd.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <string>
#include <vector>

#include "../ros/temp_dir.h"
#include "burrow/ros/bridge/bag_cloud_source.h"
#include "burrow/ros/bridge/bag_recorder.h"
#include "burrow/ros/bridge/point_cloud2.h"

namespace burrow::ros {
namespace {

std::vector<std::uint8_t> read_all(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void write_all(const std::filesystem::path& p, const std::vector<std::uint8_t>& bytes) {
  std::ofstream out(p, std::ios::binary);
  out.write(reinterpret_cast<const char*>(bytes.data()),
            static_cast<std::streamsize>(bytes.size()));
}

std::uint32_t u32_at(const std::vector<std::uint8_t>& b, std::size_t at) {
  std::uint32_t v;
  std::memcpy(&v, b.data() + at, 4);
  return v;
}

void put_u32(std::vector<std::uint8_t>& b, std::size_t at, std::uint32_t v) {
  std::memcpy(b.data() + at, &v, 4);
}

// Where a header field's value starts: the field is "<name>=<value>".
std::size_t value_of(const std::vector<std::uint8_t>& b, const std::string& name,
                     std::size_t from = 0) {
  const std::string key = name + "=";
  const auto it =
      std::search(b.begin() + static_cast<std::ptrdiff_t>(from), b.end(), key.begin(), key.end());
  if (it == b.end()) throw std::runtime_error("no field " + name);
  return static_cast<std::size_t>(it - b.begin()) + key.size();
}

// The bag's top-level records, walked as the format describes them.
struct Record {
  std::size_t pos = 0;
  unsigned char op = 0;
  std::size_t data_pos = 0;
  std::uint32_t data_len = 0;
};

std::vector<Record> records(const std::vector<std::uint8_t>& b) {
  std::vector<Record> out;
  for (std::size_t pos = 13; pos + 4 <= b.size();) {
    Record r;
    r.pos = pos;
    const std::uint32_t header_len = u32_at(b, pos);
    for (std::size_t f = pos + 4; f < pos + 4 + header_len; f += 4 + u32_at(b, f)) {
      if (u32_at(b, f) == 4 && std::memcmp(b.data() + f + 4, "op=", 3) == 0) r.op = b[f + 7];
    }
    r.data_len = u32_at(b, pos + 4 + header_len);
    r.data_pos = pos + 8 + header_len;
    pos = r.data_pos + r.data_len;
    out.push_back(r);
  }
  return out;
}

sensor_msgs::PointCloud2 cloud_msg(float x) {
  sensor::PointCloud c;
  c.points = {{x, 0.0f, 0.0f}, {0.0f, x, 1.0f}};
  return to_point_cloud2(c, "sensor", ::ros::Time(100.0));
}

// A valid bag: one cloud on /points, nothing else.
std::filesystem::path write_bag(const TempDir& dir) {
  const auto path = dir.path() / "good.bag";
  rosbag::Bag bag(path.string(), rosbag::bagmode::Write);
  bag.write("/points", ::ros::Time(100.0), cloud_msg(1.5f));
  bag.close();
  return path;
}

std::string refusal(const std::filesystem::path& path) {
  try {
    BagCloudSource source(path);
    sensor::StampedCloud c;
    while (source.next(c)) {
    }
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "accepted";
}

template <class Msg>
std::vector<std::uint8_t> serialized(const Msg& m) {
  std::vector<std::uint8_t> b(::ros::serialization::serializationLength(m));
  ::ros::serialization::OStream out(b.data(), static_cast<std::uint32_t>(b.size()));
  ::ros::serialization::serialize(out, m);
  return b;
}

TEST(BagFormat, AValidBagPasses) {
  TempDir dir;
  EXPECT_EQ(check_bag_layout(write_bag(dir)), "");
}

// The bags burrow records (several chunks' worth of clouds, tf, tf_static, odometry) pass and
// read back whole.
TEST(BagFormat, RecordedBagsPassAndReadBack) {
  TempDir dir;
  const auto path = dir.path() / "recorded.bag";
  sensor::PointCloud cloud;
  for (int k = 0; k < 20000; ++k)
    cloud.points.push_back({0.001f * static_cast<float>(k), 1.0f, -0.5f});
  {
    BagRecorder bag(path);
    for (int k = 0; k < 8; ++k)
      bag.write({0.1 * k, &cloud, sensor::Pose::Identity(), sensor::Pose::Identity()});
  }
  EXPECT_EQ(check_bag_layout(path), "");
  BagCloudSource source(path);
  sensor::StampedCloud c;
  int read = 0;
  while (source.next(c)) {
    EXPECT_EQ(c.points.size(), cloud.points.size());
    ++read;
  }
  EXPECT_EQ(read, 8);
}

// rosbag record --bz2 / --lz4: the chunks' contents are not checked, their sizes and the index
// offsets into them are, and a compressed bag reads back whole.
TEST(BagFormat, CompressedBagsPassAndReadBack) {
  TempDir dir;
  for (const auto compression : {rosbag::compression::BZ2, rosbag::compression::LZ4}) {
    const auto path = dir.path() / "compressed.bag";
    {
      rosbag::Bag bag(path.string(), rosbag::bagmode::Write);
      bag.setCompression(compression);
      tf2_msgs::TFMessage tf;
      tf.transforms.resize(1);
      tf.transforms[0].header.frame_id = "map";
      tf.transforms[0].header.stamp = ::ros::Time(100.0);
      tf.transforms[0].child_frame_id = "sensor";
      tf.transforms[0].transform.rotation.w = 1.0;
      bag.write("/tf_static", ::ros::Time(100.0), tf);
      bag.write("/points", ::ros::Time(100.0), cloud_msg(1.0f));
      bag.write("/points", ::ros::Time(100.0), cloud_msg(2.0f));
    }
    EXPECT_EQ(check_bag_layout(path), "");
    BagCloudSource source(path);
    sensor::StampedCloud c;
    ASSERT_TRUE(source.next(c));
    EXPECT_EQ(c.points.points.at(0).x(), 1.0f);
    ASSERT_TRUE(source.next(c));
    EXPECT_EQ(c.points.points.at(0).x(), 2.0f);
    EXPECT_FALSE(source.next(c));
  }
}

// fuzz/regressions/bag_fuzz/connection-record-header-length: librosbag allocated the 4 GiB a
// connection record's header length claimed, when it read the index.
TEST(BagFormat, ConnectionRecordHeaderLengthPastTheFileIsRefused) {
  TempDir dir;
  const auto path = write_bag(dir);
  std::vector<std::uint8_t> b = read_all(path);
  std::uint64_t index_pos;
  std::memcpy(&index_pos, b.data() + value_of(b, "index_pos"), 8);
  ASSERT_LT(index_pos + 4, b.size());
  put_u32(b, index_pos, 0xfffffff0u);
  write_all(path, b);
  const std::string why = refusal(path);
  EXPECT_NE(why.find(path.string()), std::string::npos) << why;
  EXPECT_NE(why.find("header length 4294967280 runs past the end"), std::string::npos) << why;
}

TEST(BagFormat, IndexPositionNotAtARecordIsRefused) {
  TempDir dir;
  const auto path = write_bag(dir);
  std::vector<std::uint8_t> b = read_all(path);
  const std::size_t at = value_of(b, "index_pos");
  std::uint64_t index_pos;
  std::memcpy(&index_pos, b.data() + at, 8);
  index_pos += 3;
  std::memcpy(b.data() + at, &index_pos, 8);
  write_all(path, b);
  EXPECT_NE(refusal(path).find("is not at a record"), std::string::npos) << refusal(path);
}

TEST(BagFormat, IndexEntryNotAtAMessageIsRefused) {
  TempDir dir;
  const auto path = write_bag(dir);
  std::vector<std::uint8_t> b = read_all(path);
  // The index record after the chunk (op 4): its one entry (time, offset) is its data.
  std::size_t entry = 0;
  for (const Record& r : records(b)) {
    if (r.op == 0x04) {
      ASSERT_EQ(r.data_len, 12u);
      entry = r.data_pos;
    }
  }
  ASSERT_NE(entry, 0u);
  put_u32(b, entry + 8, u32_at(b, entry + 8) + 1);
  write_all(path, b);
  EXPECT_NE(refusal(path).find("is not at a message"), std::string::npos) << refusal(path);
}

TEST(BagFormat, UnknownCompressionAndOldVersionsAreRefused) {
  TempDir dir;
  const auto path = write_bag(dir);
  std::vector<std::uint8_t> b = read_all(path);
  const std::size_t at = value_of(b, "compression");
  std::memcpy(b.data() + at, "zip!", 4);
  write_all(path, b);
  EXPECT_NE(refusal(path).find("unknown compression 'zip!'"), std::string::npos) << refusal(path);
  write_all(path, std::vector<std::uint8_t>{'#', 'R', 'O', 'S', 'B', 'A', 'G', ' ', 'V', '1', '.',
                                            '2', '\n'});
  EXPECT_NE(refusal(path).find("not a version 2.0 bag"), std::string::npos) << refusal(path);
}

// ROS's deserialisation resizes to the element count before it checks the bytes are there.
TEST(BagFormat, PointCloud2CountsMustFitTheMessage) {
  const sensor_msgs::PointCloud2 m = cloud_msg(2.0f);
  std::vector<std::uint8_t> b = serialized(m);
  EXPECT_EQ(check_point_cloud2_bytes(b.data(), b.size()), "");
  // Layout: header (seq, stamp, frame_id), height, width, fields count at 4 + 8 + 4 + 6 + 8.
  const std::size_t fields_at = 4 + 8 + 4 + m.header.frame_id.size() + 8;
  ASSERT_EQ(u32_at(b, fields_at), m.fields.size());
  std::vector<std::uint8_t> bad = b;
  put_u32(bad, fields_at, 0x40000000u);
  EXPECT_NE(check_point_cloud2_bytes(bad.data(), bad.size()).find("claims 1073741824 fields"),
            std::string::npos);
  // The data length: the last 4 + data + 1 (is_dense) bytes.
  const std::size_t data_at = b.size() - 1 - m.data.size() - 4;
  ASSERT_EQ(u32_at(b, data_at), m.data.size());
  bad = b;
  put_u32(bad, data_at, 0xffffff00u);
  EXPECT_NE(check_point_cloud2_bytes(bad.data(), bad.size()).find("claims 4294967040 data bytes"),
            std::string::npos);
  EXPECT_NE(check_point_cloud2_bytes(b.data(), b.size() - 2), "");
}

TEST(BagFormat, TfMessageCountMustFitTheMessage) {
  tf2_msgs::TFMessage m;
  m.transforms.resize(2);
  m.transforms[0].child_frame_id = "base";
  std::vector<std::uint8_t> b = serialized(m);
  EXPECT_EQ(check_tf_message_bytes(b.data(), b.size()), "");
  put_u32(b, 0, 0x10000000u);
  EXPECT_NE(check_tf_message_bytes(b.data(), b.size()).find("claims 268435456 transforms"),
            std::string::npos);
}

}  // namespace
}  // namespace burrow::ros
