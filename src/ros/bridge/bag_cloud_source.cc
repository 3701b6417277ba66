#include "ros/bridge/bag_cloud_source.h"

#include <rosbag/bag.h>
#include <rosbag/exceptions.h>
#include <rosbag/view.h>
#include <sensor_msgs/PointCloud2.h>
#include <tf2/buffer_core.h>
#include <tf2/exceptions.h>
#include <tf2_msgs/TFMessage.h>

#include <stdexcept>

#include "ros/bridge/point_cloud2.h"
#include "ros/bridge/transforms.h"

namespace burrow::ros {

struct BagCloudSource::Reader {
  rosbag::Bag bag;
  std::unique_ptr<tf2::BufferCore> tf;
  std::unique_ptr<rosbag::View> clouds;
  rosbag::View::iterator it;
};

BagCloudSource::BagCloudSource(const std::filesystem::path& path, BagSourceOptions options)
    : path_(path), options_(std::move(options)), reader_(std::make_unique<Reader>()) {
  Reader& r = *reader_;
  const std::string name = path_.string();
  try {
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
      const auto msg = m.instantiate<tf2_msgs::TFMessage>();
      if (!msg) {
        throw std::runtime_error("bag " + name + ": " + m.getTopic() + " is " + m.getDataType() +
                                 ", not tf2_msgs/TFMessage");
      }
      for (const auto& t : msg->transforms) r.tf->setTransform(t, "bag " + name, is_static);
    }
    r.clouds = std::make_unique<rosbag::View>(r.bag, rosbag::TopicQuery(options_.cloud_topic));
    clouds_in_bag_ = static_cast<std::int64_t>(r.clouds->size());
    if (clouds_in_bag_ == 0) {
      throw std::runtime_error("bag " + name + " has no messages on topic '" +
                               options_.cloud_topic + "'");
    }
    for (const rosbag::ConnectionInfo* c : r.clouds->getConnections()) {
      if (c->datatype != "sensor_msgs/PointCloud2") {
        throw std::runtime_error("bag " + name + ": topic '" + options_.cloud_topic + "' is " +
                                 c->datatype + ", not sensor_msgs/PointCloud2");
      }
    }
    r.it = r.clouds->begin();
  } catch (const rosbag::BagException& e) {
    throw std::runtime_error("cannot read bag " + name + ": " + e.what());
  }
}

BagCloudSource::~BagCloudSource() = default;

bool BagCloudSource::next(sensor::StampedCloud& out) {
  Reader& r = *reader_;
  try {
    for (; r.it != r.clouds->end(); ++r.it) {
      const auto msg = r.it->instantiate<sensor_msgs::PointCloud2>();
      ++read_;
      if (!msg) {
        throw std::runtime_error("bag " + path_.string() + ", message " + std::to_string(read_) +
                                 " on " + options_.cloud_topic + " is not a PointCloud2");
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
        throw std::runtime_error("bag " + path_.string() + ", message " + std::to_string(read_) +
                                 " on " + options_.cloud_topic + ": " + e.what());
      }
      nonfinite_skipped_ += static_cast<std::int64_t>(c.nonfinite_skipped);
      out.stamp_s = msg->header.stamp.toSec();
      out.points = std::move(c.cloud);
      out.sensor_pose = from_transform_msg(tf.transform);
      ++r.it;
      return true;
    }
  } catch (const rosbag::BagException& e) {
    throw std::runtime_error("cannot read bag " + path_.string() + ": " + e.what());
  }
  return false;
}

std::string BagCloudSource::describe() const {
  return "bag " + path_.string() + " (" + std::to_string(clouds_in_bag_) + " clouds on " +
         options_.cloud_topic + ")";
}

}  // namespace burrow::ros
