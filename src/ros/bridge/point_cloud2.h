#pragma once

// sensor_msgs/PointCloud2 <-> sensor::PointCloud. Reading follows the message's own layout:
// the x, y and z fields wherever their offsets put them inside point_step, float32 or float64,
// either byte order, rows row_step bytes apart. An unorganised cloud (height 1) loses its points
// with a non-finite coordinate (drivers mark missing returns with NaN). An organised one (height
// above 1: a spinning lidar's rings as rows and its firings as columns, as Ouster's and the
// organised Velodyne drivers publish them) keeps every point, NaN ones too, and says so in its
// sensor::ScanLayout (beams = height, ring-major), so that the lidar's free-space test takes each
// column for a firing instead of binning the points by azimuth; the measurement builder skips
// and counts the non-finite points. An unorganised cloud whose points carry an integer `ring`
// field, in the order of their firings (as the Velodyne drivers publish them: a firing ends
// where a ring comes again), becomes such a scan too: firing-major, beams = the highest ring + 1,
// each ring a firing did not return a NaN point in its place. Rings that do not describe a scan
// in that order (a ring outside [0, 1024), firings less than half full) leave it a plain cloud.
// A "column" field is not read. A message whose layout cannot hold what it claims is
// rejected with std::invalid_argument saying what is wrong, never read past its data.

#include <sensor_msgs/PointCloud2.h>

#include <cstddef>
#include <string>

#include "burrow/sensor/point_cloud.h"

namespace burrow::ros {

struct CloudConversion {
  // Unorganised: the finite points, in message order; organised: every point, row after row,
  // with its layout; with rings: the firings, NaN for each ring a firing lacks (timestamp_s =
  // header stamp).
  sensor::PointCloud cloud;
  std::size_t nonfinite_skipped = 0;  // left out (unorganised clouds)
  std::size_t nonfinite_kept = 0;     // in their place (organised clouds, firings from rings)
  bool firings_from_rings = false;    // an unorganised cloud's firings rebuilt from its rings
  std::size_t returns_filled = 0;     // firings from rings: NaN where the message had no point
};

// Throws std::invalid_argument for a malformed message (missing or duplicated x/y/z field, a
// datatype other than float32/float64, a field or point outside point_step, row_step too small,
// data shorter than height * row_step).
CloudConversion from_point_cloud2(const sensor_msgs::PointCloud2& msg);

// x, y, z float32 at offsets 0, 4, 8, point_step 12, the host's byte order; every point written
// as is (is_dense false when one is not finite). An organised scan (cloud.layout) becomes an
// organised message, a ring a row (height = beams, width = firings), which from_point_cloud2
// reads back to the same scan in ring-major order; any other cloud is one row (height 1).
sensor_msgs::PointCloud2 to_point_cloud2(const sensor::PointCloud& cloud,
                                         const std::string& frame_id, const ::ros::Time& stamp);

}  // namespace burrow::ros
