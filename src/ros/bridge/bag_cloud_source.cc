#include "burrow/ros/bridge/bag_cloud_source.h"

#include <rosbag/bag.h>
#include <rosbag/exceptions.h>
#include <rosbag/view.h>
#include <sensor_msgs/PointCloud2.h>
#include <tf2/buffer_core.h>
#include <tf2/exceptions.h>
#include <tf2_msgs/TFMessage.h>

#include <boost/make_shared.hpp>
#include <stdexcept>
#include <vector>

#include "burrow/ros/bridge/bag_format.h"
#include "burrow/ros/bridge/point_cloud2.h"
#include "burrow/ros/bridge/transforms.h"

namespace burrow::ros {
namespace {

// The reader's own errors, which name the bag already: passed on as they are, while whatever
// librosbag, ROS's time and deserialisation or tf2 throw is wrapped to name the bag.
struct BagError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// m.instantiate<Msg>(), but the serialised bytes are checked first: ROS's deserialisation
// resizes a vector to the count the message claims before it checks the bytes are there.
// Null when the message is not a Msg, as instantiate() would return.
template <class Msg>
boost::shared_ptr<Msg> read_message(const rosbag::MessageInstance& m,
                                    std::string (*check)(const std::uint8_t*, std::size_t),
                                    std::vector<std::uint8_t>& buffer, const std::string& where) {
  if (!m.isType<Msg>()) return nullptr;
  const std::uint32_t size = m.size();
  // A message lies inside its chunk (checked for an uncompressed one by check_bag_layout).
  if (size > kMaxChunkBytes) {
    throw BagError(where + " claims " + std::to_string(size) + " bytes");
  }
  buffer.resize(size);
  ::ros::serialization::OStream out(buffer.data(), size);
  m.write(out);
  if (const std::string why = check(buffer.data(), buffer.size()); !why.empty()) {
    throw BagError(where + " is malformed: " + why);
  }
  auto msg = boost::make_shared<Msg>();
  ::ros::serialization::IStream in(buffer.data(), size);
  ::ros::serialization::deserialize(in, *msg);
  return msg;
}

}  // namespace

struct BagCloudSource::Reader {
  rosbag::Bag bag;
  std::unique_ptr<tf2::BufferCore> tf;
  std::unique_ptr<rosbag::View> clouds;
  rosbag::View::iterator it;
  std::vector<std::uint8_t> buffer;  // one serialised message, reused
};

BagCloudSource::BagCloudSource(const std::filesystem::path& path, BagSourceOptions options)
    : path_(path), options_(std::move(options)), reader_(std::make_unique<Reader>()) {
  Reader& r = *reader_;
  const std::string name = path_.string();
  try {
    // librosbag trusts the file's lengths and offsets: refuse a bag they would take it outside.
    if (const std::string why = check_bag_layout(path_); !why.empty()) {
      throw BagError("cannot read bag " + name + ": " + why);
    }
    r.bag.open(name, rosbag::bagmode::Read);
    // The whole bag's tf, so that any cloud's stamp can be looked up: the cache spans the bag.
    rosbag::View everything(r.bag);
    const double span = everything.size() == 0
                            ? 0.0
                            : (everything.getEndTime() - everything.getBeginTime()).toSec();
    r.tf = std::make_unique<tf2::BufferCore>(::ros::Duration(span + 10.0));
    rosbag::View tf_view(r.bag, rosbag::TopicQuery(std::vector<std::string>{"/tf", "/tf_static"}));
    for (const rosbag::MessageInstance& m : tf_view) {
      const bool is_static = m.getTopic() == "/tf_static";
      const auto msg = read_message<tf2_msgs::TFMessage>(
          m, check_tf_message_bytes, r.buffer, "bag " + name + ", a message on " + m.getTopic());
      if (!msg) {
        throw BagError("bag " + name + ": " + m.getTopic() + " is " + m.getDataType() +
                       ", not tf2_msgs/TFMessage");
      }
      for (const auto& t : msg->transforms) r.tf->setTransform(t, "bag " + name, is_static);
    }
    r.clouds = std::make_unique<rosbag::View>(r.bag, rosbag::TopicQuery(options_.cloud_topic));
    clouds_in_bag_ = static_cast<std::int64_t>(r.clouds->size());
    if (clouds_in_bag_ == 0) {
      throw BagError("bag " + name + " has no messages on topic '" + options_.cloud_topic + "'");
    }
    for (const rosbag::ConnectionInfo* c : r.clouds->getConnections()) {
      if (c->datatype != "sensor_msgs/PointCloud2") {
        throw BagError("bag " + name + ": topic '" + options_.cloud_topic + "' is " + c->datatype +
                       ", not sensor_msgs/PointCloud2");
      }
    }
    r.it = r.clouds->begin();
  } catch (const BagError&) {
    throw;
  } catch (const std::exception& e) {
    throw std::runtime_error("cannot read bag " + name + ": " + e.what());
  }
}

BagCloudSource::~BagCloudSource() = default;

bool BagCloudSource::next(sensor::StampedCloud& out) {
  Reader& r = *reader_;
  try {
    for (; r.it != r.clouds->end(); ++r.it) {
      ++read_;
      const std::string where = "bag " + path_.string() + ", message " + std::to_string(read_) +
                                " on " + options_.cloud_topic;
      const auto msg =
          read_message<sensor_msgs::PointCloud2>(*r.it, check_point_cloud2_bytes, r.buffer, where);
      if (!msg) {
        throw BagError(where + " is not a PointCloud2");
      }
      geometry_msgs::TransformStamped tf;
      try {
        tf = r.tf->lookupTransform(options_.map_frame, msg->header.frame_id, msg->header.stamp);
      } catch (const tf2::TransformException&) {
        ++dropped_without_tf_;
        continue;
      }
      CloudConversion c;
      try {
        c = from_point_cloud2(*msg);
      } catch (const std::invalid_argument& e) {
        throw BagError(where + ": " + e.what());
      }
      // An organised cloud keeps its non-finite points for the measurement builder, which skips
      // them: counted here all the same.
      nonfinite_skipped_ += static_cast<std::int64_t>(c.nonfinite_skipped + c.nonfinite_kept);
      out.stamp_s = msg->header.stamp.toSec();
      out.points = std::move(c.cloud);
      out.sensor_pose = from_transform_msg(tf.transform);
      ++r.it;
      return true;
    }
  } catch (const BagError&) {
    throw;
  } catch (const std::exception& e) {
    throw std::runtime_error("cannot read bag " + path_.string() + ": " + e.what());
  }
  return false;
}

std::string BagCloudSource::describe() const {
  return "bag " + path_.string() + " (" + std::to_string(clouds_in_bag_) + " clouds on " +
         options_.cloud_topic + ")";
}

}  // namespace burrow::ros
