// Cloud -> measurements -> DenseGrid::fuse_all, checked against equations (1)-(2) of the paper
// written out by hand.

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <vector>

#include "burrow/map/dense_grid.h"
#include "burrow/sensor/cloud_to_measurements.h"

namespace burrow::sensor {
namespace {

using map::CellIndex;

struct Scan {
  PointCloud cloud;
  Pose pose;
  std::map<CellIndex, std::pair<double, double>> truth;  // cell -> (height, variance) measured
};

// One point at the centre of each cell of [i0, i1) x [j0, j1), at `height(i, j)`, seen from
// `pose`; the variance is the D435 closed form sigma = 1 mm + 2.4 mm/m^2 r^2 at the point's range.
template <class Height>
Scan scan_of(const Pose& pose, int i0, int i1, int j0, int j1, Height height) {
  Scan s;
  s.pose = pose;
  const double res = 0.1;
  const Pose inv = pose.inverse();
  for (int i = i0; i < i1; ++i) {
    for (int j = j0; j < j1; ++j) {
      const double z = height(i, j);
      const Eigen::Vector3f p =
          (inv * Eigen::Vector3d((i + 0.5) * res, (j + 0.5) * res, z)).cast<float>();
      s.cloud.points.push_back(p);
      const double r = p.cast<double>().norm();
      const double sigma = 0.001 + 0.0024 * r * r;
      s.truth[{i, j}] = {z, sigma * sigma};
    }
  }
  return s;
}

Pose pose_at(double x, double y, double z, double yaw) {
  Pose pose = Pose::Identity();
  pose.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).matrix();
  pose.translation() = Eigen::Vector3d(x, y, z);
  return pose;
}

TEST(FusionEndToEnd, TwoScansFuseByEquationsOneAndTwo) {
  const map::MapGeometry geo(0.1);
  map::DenseGrid grid(geo);
  HeightMeasurementBuilder builder(geo);  // D435 defaults

  auto slope = [](int i, int j) { return 0.01 * i + 0.002 * j; };
  const Scan a = scan_of(pose_at(0.0, 0.0, 0.6, 0.0), 3, 15, -5, 5, slope);
  const Scan b = scan_of(pose_at(0.8, 0.3, 0.65, 0.4), 8, 20, -5, 5,
                         [&](int i, int j) { return slope(i, j) + 0.03; });

  const MeasurementBatch& ma = builder.build(a.cloud, a.pose, grid);
  EXPECT_EQ(ma.measurements.size(), a.truth.size());
  grid.fuse_all(ma.measurements);
  const MeasurementBatch& mb = builder.build(b.cloud, b.pose, grid);
  EXPECT_EQ(mb.measurements.size(), b.truth.size());
  EXPECT_EQ(mb.stats.points_used, b.cloud.size());
  grid.fuse_all(mb.measurements);

  EXPECT_EQ(grid.known_cells(), 17u * 10u);  // i in [3, 20), j in [-5, 5)
  std::size_t fused = 0;
  grid.for_each_known([&](CellIndex c, const map::Cell& cell) {
    const auto ia = a.truth.find(c);
    const auto ib = b.truth.find(c);
    double h = 0.0, v = 0.0;
    if (ia != a.truth.end() && ib != b.truth.end()) {
      const auto [z1, v1] = ia->second;  // the prior after the first scan
      const auto [z2, v2] = ib->second;
      h = (v2 * z1 + v1 * z2) / (v2 + v1);  // (1)
      v = (v2 * v1) / (v2 + v1);            // (2)
      ++fused;
    } else if (ia != a.truth.end()) {
      std::tie(h, v) = ia->second;
    } else {
      ASSERT_NE(ib, b.truth.end()) << c.i << "," << c.j;
      std::tie(h, v) = ib->second;
    }
    EXPECT_NEAR(cell.height, h, 1e-6) << c.i << "," << c.j;
    EXPECT_NEAR(cell.variance, v, 1e-5 * v) << c.i << "," << c.j;
  });
  EXPECT_EQ(fused, 7u * 10u);  // i in [8, 15)
}

}  // namespace
}  // namespace burrow::sensor
