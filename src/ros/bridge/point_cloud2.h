#pragma once

// sensor_msgs/PointCloud2 <-> sensor::PointCloud. Reading follows the message's own layout:
// the x, y and z fields wherever their offsets put them inside point_step, float32 or float64,
// either byte order, rows row_step bytes apart; points with a non-finite coordinate are skipped
// (drivers mark missing returns with NaN). A message whose layout cannot hold what it claims is
// rejected with std::invalid_argument saying what is wrong, never read past its data.

#include <sensor_msgs/PointCloud2.h>

#include <cstddef>
#include <string>

#include "burrow/sensor/point_cloud.h"

namespace burrow::ros {

struct CloudConversion {
  sensor::PointCloud cloud;  // the finite points, in message order (timestamp_s = header stamp)
  std::size_t nonfinite_skipped = 0;
};

// Throws std::invalid_argument for a malformed message (missing or duplicated x/y/z field, a
// datatype other than float32/float64, a field or point outside point_step, row_step too small,
// data shorter than height * row_step).
CloudConversion from_point_cloud2(const sensor_msgs::PointCloud2& msg);

// An unorganised cloud (height 1): x, y, z float32 at offsets 0, 4, 8, point_step 12, the
// host's byte order; every point written as is (is_dense false when one is not finite).
sensor_msgs::PointCloud2 to_point_cloud2(const sensor::PointCloud& cloud,
                                         const std::string& frame_id, const ::ros::Time& stamp);

}  // namespace burrow::ros
