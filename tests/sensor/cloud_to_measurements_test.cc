#include "burrow/sensor/cloud_to_measurements.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <map>
#include <numbers>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "burrow/map/checksum.h"
#include "burrow/map/dense_grid.h"

namespace burrow::sensor {
namespace {

using map::CellIndex;
using map::CellMeasurement;
using map::MapGeometry;

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr float kNanF = std::numeric_limits<float>::quiet_NaN();
constexpr float kInfF = std::numeric_limits<float>::infinity();

// Filter settings that let every point through the top-surface tests.
SurfaceFilterConfig no_surface_filter() {
  SurfaceFilterConfig f;
  f.clearance_m = kInf;
  f.cell_gap_m = kInf;
  f.map_gap_m = kInf;
  return f;
}

// Rotation by `angle` about unit `axis`, Rodrigues' formula written out: R = I + sin K + (1-cos)
// K^2.
Eigen::Matrix3d rodrigues(Eigen::Vector3d axis, double angle) {
  axis.normalize();
  Eigen::Matrix3d k;
  k << 0, -axis.z(), axis.y(), axis.z(), 0, -axis.x(), -axis.y(), axis.x(), 0;
  return Eigen::Matrix3d::Identity() + std::sin(angle) * k + (1.0 - std::cos(angle)) * k * k;
}

Pose make_pose(const Eigen::Matrix3d& r, const Eigen::Vector3d& t) {
  Pose pose = Pose::Identity();
  pose.linear() = r;
  pose.translation() = t;
  return pose;
}

// Map-frame points into the sensor frame of `pose` (how a synthetic scene becomes a scan).
PointCloud to_sensor_frame(const std::vector<Eigen::Vector3d>& map_points, const Pose& pose) {
  PointCloud cloud;
  const Pose inv = pose.inverse();
  for (const auto& p : map_points) cloud.points.push_back((inv * p).cast<float>());
  return cloud;
}

bool sorted_strictly(const std::vector<CellMeasurement>& ms) {
  for (std::size_t k = 1; k < ms.size(); ++k) {
    if (!(ms[k - 1].index < ms[k].index)) return false;
  }
  return true;
}

std::size_t accounted(const MeasurementStats& s) {
  return s.non_finite + s.out_of_range + s.above_clearance + s.outside_map + s.over_free_space +
         s.above_cell_floor + s.above_map_surface + s.points_used;
}

void expect_same_bits(const MeasurementBatch& a, const MeasurementBatch& b) {
  EXPECT_EQ(a.stats, b.stats);
  ASSERT_EQ(a.measurements.size(), b.measurements.size());
  for (std::size_t k = 0; k < a.measurements.size(); ++k) {
    EXPECT_EQ(a.measurements[k].index, b.measurements[k].index) << k;
    EXPECT_EQ(std::bit_cast<std::uint32_t>(a.measurements[k].measurement.height),
              std::bit_cast<std::uint32_t>(b.measurements[k].measurement.height))
        << k;
    EXPECT_EQ(std::bit_cast<std::uint32_t>(a.measurements[k].measurement.variance),
              std::bit_cast<std::uint32_t>(b.measurements[k].measurement.variance))
        << k;
  }
}

// ---------------------------------------------------------------------------------------------
// SE(3)

TEST(HeightMeasurementBuilder, TransformsPointsByHandComputedSe3) {
  // Yaw of 90 degrees: (x, y, z) -> (-y, x, z), then + t. Cells of 1 m, points mid-cell.
  const MapGeometry geo(1.0);
  HeightMeasurementBuilder builder(geo, RgbdNoiseModel{}, no_surface_filter());
  const Pose yaw = make_pose(rodrigues({0, 0, 1}, std::numbers::pi / 2), {10.2, 20.1, 1.0});
  PointCloud cloud;
  cloud.points = {{2.0f, 0.3f, -0.2f}, {-1.0f, 4.0f, 0.6f}};
  const MeasurementBatch& out = builder.build(cloud, yaw);
  ASSERT_EQ(out.measurements.size(), 2u);
  // (2, 0.3, -0.2) -> (10.2 - 0.3, 20.1 + 2, 0.8) = (9.9, 22.1, 0.8): cell (9, 22).
  // (-1, 4, 0.6)   -> (10.2 - 4, 20.1 - 1, 1.6)  = (6.2, 19.1, 1.6): cell (6, 19).
  EXPECT_EQ(out.measurements[0].index, (CellIndex{6, 19}));
  EXPECT_NEAR(out.measurements[0].measurement.height, 1.6, 1e-6);
  EXPECT_EQ(out.measurements[1].index, (CellIndex{9, 22}));
  EXPECT_NEAR(out.measurements[1].measurement.height, 0.8, 1e-6);
  // Variance from the range in the sensor frame, not the map frame.
  const RgbdNoiseModel m;
  EXPECT_NEAR(out.measurements[1].measurement.variance, m.variance(std::sqrt(4.0 + 0.09 + 0.04)),
              1e-9);
}

TEST(HeightMeasurementBuilder, BinsPointsAtCellBordersAsTryIndexOf) {
  // The points are binned a batch at a time by a branch-free floor of their own; each must land
  // in the cell MapGeometry::try_index_of gives its map-frame position, one ulp either side of
  // every border, at negative and positive indices, and at the same height bits as the pose's
  // transform (a single point per cloud, so the cell holds that point).
  const MapGeometry geo(0.075);
  HeightMeasurementBuilder builder(geo, RgbdNoiseModel{}, no_surface_filter());
  const Pose pose = make_pose(Eigen::Matrix3d::Identity(), {0.0, 2.0, 0.5});
  PointCloud cloud;
  cloud.points.resize(1);
  int checked = 0;
  for (int k = -40; k <= 40; ++k) {
    // The float nearest the border and its neighbours (the map-frame x is the float's value).
    const float border = static_cast<float>(k * 0.075);
    for (float x : {std::nextafter(border, -1e9f), border, std::nextafter(border, 1e9f)}) {
      cloud.points[0] = Eigen::Vector3f(x, 0.5f, -0.1f);
      const Eigen::Vector3d q = pose * cloud.points[0].cast<double>();
      const MeasurementBatch& out = builder.build(cloud, pose);
      ASSERT_EQ(out.measurements.size(), 1u) << x;
      const auto want = geo.try_index_of(q.x(), q.y());
      ASSERT_TRUE(want.has_value());
      EXPECT_EQ(out.measurements[0].index, *want) << x;
      EXPECT_EQ(std::bit_cast<std::uint32_t>(out.measurements[0].measurement.height),
                std::bit_cast<std::uint32_t>(static_cast<float>(q.z())))
          << x;
      ++checked;
    }
  }
  EXPECT_EQ(checked, 243);
}

TEST(HeightMeasurementBuilder, TransformsPointsByGeneralRotation) {
  const MapGeometry geo(0.05);
  HeightMeasurementBuilder builder(geo, RgbdNoiseModel{}, no_surface_filter());
  const Eigen::Matrix3d r = rodrigues({1.0, 2.0, -0.5}, 0.9);
  const Eigen::Vector3d t(-3.3, 7.1, 0.4);
  const Pose pose = make_pose(r, t);
  PointCloud cloud;
  cloud.points = {{1.0f, 0.0f, 0.0f}, {0.0f, 2.0f, 0.0f}, {0.0f, 0.0f, 3.0f}, {1.5f, -2.5f, 0.7f}};
  const MeasurementBatch& out = builder.build(cloud, pose);
  ASSERT_EQ(out.measurements.size(), cloud.size());
  for (const auto& pf : cloud.points) {
    // q_a = sum_b R_ab p_b + t_a, by hand.
    double q[3];
    for (int a = 0; a < 3; ++a) {
      q[a] = t[a];
      for (int b = 0; b < 3; ++b) q[a] += r(a, b) * static_cast<double>(pf[b]);
    }
    const double fi = q[0] / 0.05 - std::floor(q[0] / 0.05);
    const double fj = q[1] / 0.05 - std::floor(q[1] / 0.05);
    ASSERT_TRUE(fi > 1e-3 && fi < 1 - 1e-3 && fj > 1e-3 && fj < 1 - 1e-3) << "point on a cell edge";
    const CellIndex want{static_cast<std::int32_t>(std::floor(q[0] / 0.05)),
                         static_cast<std::int32_t>(std::floor(q[1] / 0.05))};
    auto it = std::find_if(out.measurements.begin(), out.measurements.end(),
                           [&](const CellMeasurement& m) { return m.index == want; });
    ASSERT_NE(it, out.measurements.end()) << want.i << "," << want.j;
    EXPECT_NEAR(it->measurement.height, q[2], 1e-6);
  }
}

// ---------------------------------------------------------------------------------------------
// Top-surface filter on a tunnel cross-section

struct Tunnel {
  std::vector<Eigen::Vector3d> points;
  std::map<CellIndex, double> expected;  // cell -> the height the output must keep
  MeasurementStats stats;                // what the builder must count
};

// 0.1 m cells. Floor over cells i in [5, 30), j in [-15, 15) at z = 0, with a 0.2 m bump; walls
// in the cells j = -16 and j = 15 rising to 2.65 m; ceiling at 2.7 m; a rock shelf at 1.2 m
// sticking out of the +y wall over the floor. Robot base at z = 0: clearance height 1.5 m; the
// cell gap is 0.95 m.
Tunnel tunnel_scene() {
  Tunnel t;
  const double res = 0.1;
  auto centre = [&](int i, int j, double z) {
    return Eigen::Vector3d((i + 0.5) * res, (j + 0.5) * res, z);
  };
  for (int i = 5; i < 30; ++i) {
    for (int j = -15; j < 15; ++j) {
      const bool bump = i >= 12 && i <= 15 && j >= -3 && j <= 2;
      const double h = bump ? 0.2 : 0.0;
      for (double di : {0.25, 0.75}) {
        for (double dj : {0.25, 0.75}) {
          t.points.emplace_back((i + di) * res, (j + dj) * res, h);
          ++t.stats.points_used;
        }
      }
      t.expected[{i, j}] = h;
      t.points.push_back(centre(i, j, 2.7));  // ceiling
      ++t.stats.above_clearance;
      if (i >= 18 && i <= 22 && j >= 10) {  // shelf, two points a cell
        t.points.push_back(centre(i, j, 1.2));
        t.points.push_back(centre(i, j, 1.21));
        t.stats.above_cell_floor += 2;
      }
    }
    for (int j : {-16, 15}) {
      for (int k = 0; k <= 26; ++k) {  // wall, z = 0.05 ... 2.65
        t.points.push_back(centre(i, j, 0.05 + 0.1 * k));
        if (k >= 15) {
          ++t.stats.above_clearance;  // z > 1.5
        } else if (k >= 10) {
          ++t.stats.above_cell_floor;  // z > 0.05 + 0.95
        } else {
          ++t.stats.points_used;
        }
      }
      t.expected[{i, j}] = 0.95;  // the wall's top below the gap: an obstacle, not the roof
    }
  }
  t.stats.points_in = t.points.size();
  t.stats.cells_measured = t.expected.size();
  return t;
}

SurfaceFilterConfig tunnel_filter() {
  SurfaceFilterConfig f;
  f.sensor_height_m = 0.5;
  f.clearance_m = 1.5;
  f.cell_gap_m = 0.95;
  return f;
}

// Sensor 0.5 m above the floor at the tunnel's start, pitched 20 degrees down, yawed a little.
Pose tunnel_pose() {
  return make_pose(
      rodrigues({0, 0, 1}, 0.1) * rodrigues({0, 1, 0}, 20.0 * std::numbers::pi / 180.0),
      {0.0, 0.05, 0.5});
}

void expect_tunnel_output(const MeasurementBatch& out, const Tunnel& scene) {
  EXPECT_EQ(out.stats, scene.stats);
  ASSERT_EQ(out.measurements.size(), scene.expected.size());
  auto want = scene.expected.begin();  // std::map order is (i, j): the output order
  for (const CellMeasurement& m : out.measurements) {
    EXPECT_EQ(m.index, want->first);
    EXPECT_NEAR(m.measurement.height, want->second, 1e-5) << m.index.i << "," << m.index.j;
    EXPECT_TRUE(map::is_valid(m.measurement));
    ++want;
  }
}

TEST(HeightMeasurementBuilder, TunnelKeepsOnlyTheFloorSurface) {
  const Tunnel scene = tunnel_scene();
  const Pose pose = tunnel_pose();
  HeightMeasurementBuilder builder(MapGeometry(0.1), RgbdNoiseModel{}, tunnel_filter());
  expect_tunnel_output(builder.build(to_sensor_frame(scene.points, pose), pose), scene);
  // The sparse path agrees.
  HeightMeasurementBuilder sorting(MapGeometry(0.1), RgbdNoiseModel{}, tunnel_filter(), 0);
  expect_tunnel_output(sorting.build(to_sensor_frame(scene.points, pose), pose), scene);
}

TEST(HeightMeasurementBuilder, WithoutFiltersTheRoofWins) {
  // The same scene with the tests switched off: the ceiling becomes every cell's height. This is
  // what the filter is for, and shows the scene does exercise it.
  const Tunnel scene = tunnel_scene();
  const Pose pose = tunnel_pose();
  HeightMeasurementBuilder builder(MapGeometry(0.1), RgbdNoiseModel{}, no_surface_filter());
  const MeasurementBatch& out = builder.build(to_sensor_frame(scene.points, pose), pose);
  EXPECT_EQ(out.stats.points_used, scene.points.size());
  for (const CellMeasurement& m : out.measurements) {
    EXPECT_NEAR(m.measurement.height, m.index.j == -16 || m.index.j == 15 ? 2.65 : 2.7, 1e-5);
  }
}

TEST(HeightMeasurementBuilder, ClearanceFollowsTheRobotBase) {
  // One cell, points at 0.1 m steps from 0 to 3 m. Sensor at z = 1.2 mounted 0.4 m above the
  // base: base at 0.8, clearance height 0.8 + 1.5 = 2.3, so 2.25 is kept and 2.35 dropped.
  SurfaceFilterConfig f = no_surface_filter();
  f.sensor_height_m = 0.4;
  f.clearance_m = 1.5;
  HeightMeasurementBuilder builder(MapGeometry(1.0), LidarNoiseModel{}, f);
  const Pose pose = make_pose(Eigen::Matrix3d::Identity(), {0.0, 0.0, 1.2});
  std::vector<Eigen::Vector3d> pts;
  for (int k = 0; k <= 30; ++k) pts.emplace_back(3.5, 0.5, 0.05 + 0.1 * k);
  const MeasurementBatch& out = builder.build(to_sensor_frame(pts, pose), pose);
  ASSERT_EQ(out.measurements.size(), 1u);
  EXPECT_NEAR(out.measurements[0].measurement.height, 2.25, 1e-6);
  EXPECT_EQ(out.stats.above_clearance, 8u);  // 2.35 ... 3.05
  EXPECT_EQ(out.stats.points_used, 23u);
}

TEST(HeightMeasurementBuilder, EqualHeightsTakeTheShorterRange) {
  // Two points of one 1 m cell at the same height; the nearer one (lower variance) is measured,
  // whichever comes first in the cloud and on either path.
  const Eigen::Vector3f near(1.2f, 0.5f, -0.2f), far(1.9f, 0.5f, -0.2f);
  const double want = RgbdNoiseModel{}.variance(near.cast<double>().norm());
  for (std::int64_t scratch :
       {HeightMeasurementBuilder::kDefaultMaxScratchCells, std::int64_t{0}}) {
    HeightMeasurementBuilder builder(MapGeometry(1.0), RgbdNoiseModel{}, {}, scratch);
    for (const PointCloud& cloud : {PointCloud{{near, far}}, PointCloud{{far, near}}}) {
      const MeasurementBatch& out = builder.build(cloud, Pose::Identity());
      ASSERT_EQ(out.measurements.size(), 1u);
      EXPECT_NEAR(out.measurements[0].measurement.variance, want, 1e-6 * want);
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Test (c): against the surface already in the map

TEST(HeightMeasurementBuilder, ShelfOverOccludedFloorIsDroppedByMapSurface) {
  // Cells i in [0, 10), j = 0: this cloud sees a shelf at 1.2 m over cells 4..6 and no floor
  // there (occluded); elsewhere floor at z = 0.
  const MapGeometry geo(0.1);
  const Pose pose = make_pose(Eigen::Matrix3d::Identity(), {-1.0, 0.05, 0.5});
  std::vector<Eigen::Vector3d> pts;
  for (int i = 0; i < 10; ++i) {
    const bool shelf = i >= 4 && i <= 6;
    pts.emplace_back((i + 0.5) * 0.1, 0.05, shelf ? 1.2 : 0.0);
  }
  const PointCloud cloud = to_sensor_frame(pts, pose);
  SurfaceFilterConfig f = tunnel_filter();
  f.map_gap_m = 0.95;

  // A map that has not seen these cells: the shelf is the best this cloud knows.
  HeightMeasurementBuilder builder(geo, RgbdNoiseModel{}, f);
  const MeasurementBatch& fresh = builder.build(cloud, pose);
  ASSERT_EQ(fresh.measurements.size(), 10u);
  EXPECT_NEAR(fresh.measurements[5].measurement.height, 1.2, 1e-6);
  EXPECT_EQ(fresh.stats.above_map_surface, 0u);

  // A map that saw the floor there before: the shelf is dropped and counted.
  map::DenseGrid grid(geo);
  for (int i = 0; i < 10; ++i) grid.set({i, 0}, {0.0f, 1e-4f});
  const MeasurementBatch& known = builder.build(cloud, pose, grid);
  ASSERT_EQ(known.measurements.size(), 7u);
  EXPECT_EQ(known.stats.above_map_surface, 3u);
  EXPECT_EQ(known.stats.points_used, 7u);
  for (const auto& m : known.measurements) {
    EXPECT_TRUE(m.index.i < 4 || m.index.i > 6);
    EXPECT_NEAR(m.measurement.height, 0.0, 1e-6);
  }

  // The same through a plain callable; a map height of 0.5 leaves 1.2 within the gap.
  const auto lookup = [](CellIndex) -> std::optional<float> { return 0.5f; };
  const MeasurementBatch& high = builder.build(cloud, pose, lookup);
  EXPECT_EQ(high.measurements.size(), 10u);
  EXPECT_EQ(high.stats.above_map_surface, 0u);

  // With the map gap switched off the map is not consulted at all.
  SurfaceFilterConfig open = f;
  open.map_gap_m = kInf;
  HeightMeasurementBuilder no_c(geo, RgbdNoiseModel{}, open);
  int calls = 0;
  const auto counting = [&calls](CellIndex) -> std::optional<float> {
    ++calls;
    return 0.0f;
  };
  EXPECT_EQ(no_c.build(cloud, pose, counting).measurements.size(), 10u);
  EXPECT_EQ(calls, 0);
}

TEST(HeightMeasurementBuilder, StorageWithOtherResolutionIsRejected) {
  HeightMeasurementBuilder builder{MapGeometry(0.1)};
  const map::DenseGrid grid(MapGeometry(0.075));
  EXPECT_THROW(builder.build(PointCloud{}, Pose::Identity(), grid), std::invalid_argument);
}

TEST(MapHeightLookup, DefaultKnowsNothing) {
  const MapHeightLookup none;
  EXPECT_FALSE(static_cast<bool>(none));
  EXPECT_EQ(none({1, 2}), std::nullopt);
  const auto f = [](CellIndex c) -> std::optional<float> {
    return c.i > 0 ? std::optional<float>(static_cast<float>(c.j)) : std::nullopt;
  };
  const MapHeightLookup some(f);
  EXPECT_TRUE(static_cast<bool>(some));
  EXPECT_EQ(some({1, 7}), 7.0f);
  EXPECT_EQ(some({0, 7}), std::nullopt);
}

// ---------------------------------------------------------------------------------------------
// Against a brute force on random clouds

struct RandomCase {
  PointCloud cloud;
  Pose pose;
};

RandomCase random_case(std::mt19937_64& rng, int n) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::normal_distribution<double> g(0.0, 1.0);
  RandomCase c;
  const Eigen::Quaterniond q(g(rng), g(rng), g(rng), g(rng));
  c.pose = make_pose(q.normalized().toRotationMatrix(), {50 * u(rng), 50 * u(rng), 2 * u(rng)});
  for (int k = 0; k < n; ++k) {
    Eigen::Vector3f p(static_cast<float>(6 * u(rng)), static_cast<float>(6 * u(rng)),
                      static_cast<float>(3 * u(rng)));
    const double roll = 0.5 * (u(rng) + 1.0);
    if (roll < 0.02) p.x() = kNanF;
    if (roll > 0.99) p.z() = -kInfF;
    c.cloud.points.push_back(p);
  }
  // A few exact duplicates and equal heights at other ranges, for the tie-break.
  for (int k = 0; k + 1 < n; k += 97) c.cloud.points[k + 1] = c.cloud.points[k];
  return c;
}

// A map that knows about a third of the cells, at heights around the sensor's.
std::optional<float> hashed_map_height(CellIndex c, double around_z) {
  const std::uint64_t h =
      map::mix64((std::uint64_t(std::uint32_t(c.i)) << 32) | std::uint32_t(c.j));
  if (h % 3 != 0) return std::nullopt;
  return static_cast<float>(around_z - 4.0 +
                            5.0 * static_cast<double>((h >> 16) & 0xffff) / 65535.0);
}

// The builder's specification, written the slow and obvious way.
MeasurementBatch brute_force(const PointCloud& cloud, const Pose& pose, const MapGeometry& geo,
                             const NoiseModel& noise, const SurfaceFilterConfig& f,
                             const MapHeightLookup& map_height) {
  MeasurementBatch out;
  MeasurementStats& st = out.stats;
  st.points_in = cloud.size();
  struct P {
    double z, r;
  };
  std::map<CellIndex, std::vector<P>> cells;
  const double clearance_z = pose.translation().z() - f.sensor_height_m + f.clearance_m;
  // (d), pair by pair: the column is the point's firing in an organised scan, otherwise the one
  // whose centre angle lies within half a column of the point's azimuth; every ray at least the
  // minimum range out counts, beyond the maximum range cut back to it.
  const ScanLayout layout = cloud.layout;
  const auto column_of = [&](std::size_t k) -> std::size_t {
    if (layout.organised()) {
      return layout.order == ScanLayout::Order::kFiringMajor ? k / layout.beams
                                                             : k % (cloud.size() / layout.beams);
    }
    const Eigen::Vector3f& p = cloud.points[k];
    const int n = f.free_space_below->azimuth_columns;
    const double az = std::atan2(static_cast<double>(p.y()), static_cast<double>(p.x()));
    const double width = 2.0 * std::numbers::pi / n;
    for (int c = 0; c < n; ++c) {
      const double d = std::remainder(az - c * width, 2.0 * std::numbers::pi);
      if (std::abs(d) <= 0.5 * width) return static_cast<std::size_t>(c);
    }
    return std::numeric_limits<std::size_t>::max();
  };
  const auto over_free_space = [&](std::size_t k) {
    if (!f.free_space_below) return false;
    const Eigen::Vector3d p = cloud.points[k].cast<double>();
    const double h = std::sqrt(p.x() * p.x() + p.y() * p.y());
    if (!(h > 0.0)) return false;
    const std::size_t column = column_of(k);
    for (std::size_t kq = 0; kq < cloud.size(); ++kq) {
      const Eigen::Vector3f& qf = cloud.points[kq];
      if (!qf.allFinite()) continue;
      const Eigen::Vector3d q = qf.cast<double>();
      const double hq = std::sqrt(q.x() * q.x() + q.y() * q.y());
      const double rq = std::sqrt(hq * hq + q.z() * q.z());
      if (!(hq > 0.0) || !(rq >= noise.min_range_m()) || column_of(kq) != column) continue;
      const double reach = rq <= noise.max_range_m() ? hq : hq * (noise.max_range_m() / rq);
      // Rounded as the builder stores them, so that ties come out alike.
      const auto reach_f = static_cast<float>(reach);
      const auto h_f = static_cast<float>(h);
      if (!(static_cast<double>(reach_f) >
            static_cast<double>(h_f) + f.free_space_below->reach_margin_m)) {
        continue;
      }
      const double slope_q = static_cast<float>(q.z() / hq);
      const double slope_p = static_cast<float>(p.z() / h);
      if (static_cast<double>(h_f) * (slope_p - slope_q) > f.free_space_below->gap_m) {
        return true;
      }
    }
    return false;
  };
  for (std::size_t k = 0; k < cloud.size(); ++k) {
    const Eigen::Vector3f& pf = cloud.points[k];
    if (!std::isfinite(pf.x()) || !std::isfinite(pf.y()) || !std::isfinite(pf.z())) {
      ++st.non_finite;
      continue;
    }
    const Eigen::Vector3d p = pf.cast<double>();
    const double r = p.norm();
    if (r < noise.min_range_m() || r > noise.max_range_m()) {
      ++st.out_of_range;
      continue;
    }
    const Eigen::Vector3d q = pose * p;
    if (q.z() > clearance_z) {
      ++st.above_clearance;
      continue;
    }
    const auto c = geo.try_index_of(q.x(), q.y());
    if (!c) {
      ++st.outside_map;
      continue;
    }
    if (over_free_space(k)) {
      ++st.over_free_space;
      continue;
    }
    cells[*c].push_back({q.z(), r});
  }
  for (const auto& [index, ps] : cells) {
    double lowest = kInf;
    for (const P& p : ps) lowest = std::min(lowest, p.z);
    const std::optional<float> h = map_height(index);
    std::vector<P> kept;
    for (const P& p : ps) {
      if (p.z > lowest + f.effective_cell_gap_m()) {
        ++st.above_cell_floor;
      } else if (h && p.z > *h + f.effective_map_gap_m()) {
        ++st.above_map_surface;
      } else {
        kept.push_back(p);
      }
    }
    st.points_used += kept.size();
    if (kept.empty()) continue;
    const P best = *std::max_element(kept.begin(), kept.end(), [](const P& a, const P& b) {
      return a.z < b.z || (a.z == b.z && a.r > b.r);
    });
    out.measurements.push_back(
        {index, {static_cast<float>(best.z), static_cast<float>(noise.variance(best.r))}});
  }
  st.cells_measured = out.measurements.size();
  return out;
}

void expect_matches_brute_force(const MeasurementBatch& got, const MeasurementBatch& want) {
  EXPECT_EQ(got.stats, want.stats);
  EXPECT_EQ(accounted(got.stats), got.stats.points_in);
  ASSERT_EQ(got.measurements.size(), want.measurements.size());
  for (std::size_t k = 0; k < got.measurements.size(); ++k) {
    const auto& a = got.measurements[k];
    const auto& b = want.measurements[k];
    ASSERT_EQ(a.index, b.index) << k;
    EXPECT_NEAR(a.measurement.height, b.measurement.height, 1e-6) << k;
    EXPECT_NEAR(a.measurement.variance, b.measurement.variance, 1e-6 * b.measurement.variance) << k;
    EXPECT_TRUE(map::is_valid(a.measurement));
  }
}

// The filter the random clouds are measured with: every test within reach of their points.
SurfaceFilterConfig random_case_filter() {
  SurfaceFilterConfig f;
  f.sensor_height_m = 0.4;
  f.clearance_m = 1.5;
  f.cell_gap_m = 0.8;
  f.map_gap_m = 0.6;
  return f;
}

TEST(HeightMeasurementBuilder, MatchesBruteForceOnRandomClouds) {
  std::mt19937_64 rng(20240611);
  const SurfaceFilterConfig f = random_case_filter();
  RgbdNoiseModel rgbd;
  rgbd.max_range_m = 6.0;  // the random box reaches ~9 m: some points out of range
  LidarNoiseModel lidar;
  lidar.min_range_m = 1.0;
  lidar.max_range_m = 6.5;
  // A range so long that the square of cells around the sensor does not fit the scratch grid:
  // the default builder then takes the two-pass dense path (bounding box first) instead of the
  // one-pass path around the sensor that the two models above take.
  LidarNoiseModel far = lidar;
  far.max_range_m = 1000.0;
  // Coarse cells hold several points each, so the gaps matter; at fine cells the cloud is sparse
  // in its bounding box, which takes the dense path's sorting branch.
  for (const double res : {0.5, 0.05}) {
    const MapGeometry geo(res);
    for (const NoiseModel& noise : {NoiseModel(rgbd), NoiseModel(lidar), NoiseModel(far)}) {
      // One dense and one sorting builder, reused over all clouds: stale scratch would show.
      HeightMeasurementBuilder dense(geo, noise, f);
      HeightMeasurementBuilder sorting(geo, noise, f, 0);
      MeasurementStats total;
      for (int trial = 0; trial < 20; ++trial) {
        const RandomCase c = random_case(rng, 500 + 250 * trial);
        const double z0 = c.pose.translation().z();
        const auto map_height = [z0](CellIndex i) { return hashed_map_height(i, z0); };
        const MeasurementBatch want = brute_force(c.cloud, c.pose, geo, noise, f, map_height);
        SCOPED_TRACE(testing::Message()
                     << "res " << res << " " << noise.name() << " trial " << trial);
        expect_matches_brute_force(dense.build(c.cloud, c.pose, map_height), want);
        expect_matches_brute_force(sorting.build(c.cloud, c.pose, map_height), want);
        total.non_finite += want.stats.non_finite;
        total.out_of_range += want.stats.out_of_range;
        total.above_clearance += want.stats.above_clearance;
        total.above_cell_floor += want.stats.above_cell_floor;
        total.above_map_surface += want.stats.above_map_surface;
      }
      // Every test did drop points somewhere, or this comparison proves little.
      EXPECT_GT(total.non_finite, 0u);
      EXPECT_GT(total.out_of_range, 0u);  // the far model too: closer than its 1 m
      EXPECT_GT(total.above_clearance, 0u);
      EXPECT_GT(total.above_cell_floor, 0u);
      EXPECT_GT(total.above_map_surface, 0u);
    }
  }
}

TEST(HeightMeasurementBuilder, CellsTakingTheirPointsAgainGetThemFromARecordOrASecondPass) {
  // Cells where (b) drops points take them all again: from a second pass over the cloud when the
  // cloud before had no such cells, from a record of the first pass when it had. Both are the
  // definition.
  std::mt19937_64 rng(20270111);
  const SurfaceFilterConfig f = random_case_filter();
  LidarNoiseModel lidar;
  lidar.min_range_m = 1.0;
  lidar.max_range_m = 6.5;
  const MapGeometry geo(0.5);
  HeightMeasurementBuilder builder(geo, lidar, f);
  const RandomCase c = random_case(rng, 2000);
  const double z0 = c.pose.translation().z();
  const auto map_height = [z0](CellIndex i) { return hashed_map_height(i, z0); };
  const MeasurementBatch want = brute_force(c.cloud, c.pose, geo, lidar, f, map_height);
  ASSERT_GT(want.stats.above_cell_floor, 0u);
  PointCloud flat;
  flat.points.assign(100, Eigen::Vector3f(2.0f, 0.0f, -0.5f));
  for (int round = 0; round < 2; ++round) {
    SCOPED_TRACE(round);
    // After a cloud without such cells: a second pass; then after one with them: the record.
    builder.build(flat, c.pose, map_height);
    expect_matches_brute_force(builder.build(c.cloud, c.pose, map_height), want);
    expect_matches_brute_force(builder.build(c.cloud, c.pose, map_height), want);
  }
}

TEST(HeightMeasurementBuilder, FreeSpaceTestMatchesBruteForceOnRandomClouds) {
  // Few, wide columns hold many points each, so rays pass under points often; the lidar's range
  // leaves points beyond it (rays free to 6.5 m) and closer than 1 m (no rays).
  std::mt19937_64 rng(20261218);
  SurfaceFilterConfig f = random_case_filter();
  f.free_space_below = FreeSpaceBelowTest{16, 0.3, 0.05};
  LidarNoiseModel lidar;
  lidar.min_range_m = 1.0;
  lidar.max_range_m = 6.5;
  for (const double res : {0.5, 0.05}) {
    const MapGeometry geo(res);
    HeightMeasurementBuilder dense(geo, lidar, f);
    HeightMeasurementBuilder sorting(geo, lidar, f, 0);
    // Streaming from the first point: the three-pass path takes test (d) too.
    HeightMeasurementBuilder streaming(geo, lidar, f,
                                       HeightMeasurementBuilder::kDefaultMaxScratchCells, 0);
    MeasurementStats total;
    for (int trial = 0; trial < 8; ++trial) {
      const RandomCase c = random_case(rng, 300 + 200 * trial);
      const double z0 = c.pose.translation().z();
      const auto map_height = [z0](CellIndex i) { return hashed_map_height(i, z0); };
      const MeasurementBatch want = brute_force(c.cloud, c.pose, geo, lidar, f, map_height);
      SCOPED_TRACE(testing::Message() << "res " << res << " trial " << trial);
      expect_matches_brute_force(dense.build(c.cloud, c.pose, map_height), want);
      expect_matches_brute_force(sorting.build(c.cloud, c.pose, map_height), want);
      expect_matches_brute_force(streaming.build(c.cloud, c.pose, map_height), want);
      // In rising and in falling slope (z over horizontal distance), as a firing's beams come
      // from most drivers: the builder then walks each column in slope order.
      PointCloud by_slope = c.cloud;
      const auto slope = [](const Eigen::Vector3f& p) {
        const double h = std::hypot(static_cast<double>(p.x()), static_cast<double>(p.y()));
        return h > 0.0 && p.allFinite() ? static_cast<double>(p.z()) / h : 0.0;
      };
      std::stable_sort(by_slope.points.begin(), by_slope.points.end(),
                       [&](const auto& a, const auto& b) { return slope(a) < slope(b); });
      const MeasurementBatch want_sorted = brute_force(by_slope, c.pose, geo, lidar, f, map_height);
      EXPECT_EQ(want_sorted.stats.over_free_space, want.stats.over_free_space);
      expect_matches_brute_force(dense.build(by_slope, c.pose, map_height), want_sorted);
      std::reverse(by_slope.points.begin(), by_slope.points.end());
      expect_matches_brute_force(dense.build(by_slope, c.pose, map_height),
                                 brute_force(by_slope, c.pose, geo, lidar, f, map_height));
      total.over_free_space += want.stats.over_free_space;
      total.points_used += want.stats.points_used;
    }
    EXPECT_GT(total.over_free_space, 0u);
    EXPECT_GT(total.points_used, 0u);
  }
}

// An organised lidar scan, firing-major: `firings` firings at random azimuths, each of `beams`
// beams from 20 degrees down to 20 degrees up at random ranges (some closer than the lidar's
// 1 m: no rays; some beyond its 6.5 m: rays free to it), with NaN points, no-return points
// 1000 km out, beams that reach exactly as far as the one before (ties of reach) and exact
// duplicates.
PointCloud organised_scan(std::mt19937_64& rng, std::uint32_t beams, std::size_t firings) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  PointCloud cloud;
  for (std::size_t f = 0; f < firings; ++f) {
    const double az = 2.0 * std::numbers::pi * u(rng);
    for (std::uint32_t b = 0; b < beams; ++b) {
      const double e = beams == 1 ? 0.0 : -0.35 + 0.7 * b / (beams - 1);
      const Eigen::Vector3d dir(std::cos(e) * std::cos(az), std::cos(e) * std::sin(az),
                                std::sin(e));
      const double roll = u(rng);
      Eigen::Vector3f p = (dir * (0.3 + 9.0 * u(rng))).cast<float>();
      if (roll < 0.03) p.x() = kNanF;
      if (roll > 0.97) p = (dir * 1e6).cast<float>();
      if (b > 0 && roll > 0.85 && roll < 0.9) {
        const Eigen::Vector3f& before = cloud.points.back();
        p.x() = before.x();
        p.y() = before.y();
      }
      if (b > 0 && roll > 0.9 && roll < 0.92) p = cloud.points.back();
      cloud.points.push_back(p);
    }
  }
  cloud.layout = {beams, ScanLayout::Order::kFiringMajor};
  return cloud;
}

// The same scan with each firing's beams reordered by `order` (firing, points of the firing).
template <class Order>
PointCloud reorder_firings(PointCloud cloud, Order order) {
  const std::size_t beams = cloud.layout.beams;
  for (std::size_t f = 0; f * beams < cloud.size(); ++f) {
    order(f, cloud.points.begin() + static_cast<std::ptrdiff_t>(f * beams),
          cloud.points.begin() + static_cast<std::ptrdiff_t>((f + 1) * beams));
  }
  return cloud;
}

// The same scan ring after ring (ScanLayout::Order::kRingMajor).
PointCloud ring_major(const PointCloud& cloud) {
  const std::size_t beams = cloud.layout.beams;
  const std::size_t firings = cloud.size() / beams;
  PointCloud out;
  out.points.resize(cloud.size());
  for (std::size_t f = 0; f < firings; ++f) {
    for (std::size_t b = 0; b < beams; ++b)
      out.points[b * firings + f] = cloud.points[f * beams + b];
  }
  out.layout = {cloud.layout.beams, ScanLayout::Order::kRingMajor};
  return out;
}

TEST(HeightMeasurementBuilder, FreeSpaceTestInOrganisedScansMatchesBruteForce) {
  // In an organised scan a column is a firing, whatever the points' azimuths. Firings of up to
  // 128 beams take the lanes (8 firings at a time: 3, 13 and 20 firings leave lanes empty), longer
  // ones the counting order; each firing's beams rising, falling, shuffled or mixed from firing
  // to firing (rising lanes beside falling ones), firing after firing or ring after ring.
  std::mt19937_64 rng(20270105);
  SurfaceFilterConfig f = random_case_filter();
  LidarNoiseModel lidar;
  lidar.min_range_m = 1.0;
  lidar.max_range_m = 6.5;
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::normal_distribution<double> g(0.0, 1.0);
  const std::pair<std::uint32_t, std::size_t> shapes[] = {
      {1, 20}, {2, 13}, {5, 8}, {16, 20}, {16, 3}, {64, 9}, {128, 8}, {129, 5}, {300, 3}};
  std::size_t dropped_in_lanes = 0, dropped_counting = 0, used = 0;
  for (const double res : {0.5, 0.05}) {
    const MapGeometry geo(res);
    for (const double margin : {0.0, 0.05}) {
      f.free_space_below = FreeSpaceBelowTest{16, 0.3, margin};
      HeightMeasurementBuilder dense(geo, lidar, f);
      HeightMeasurementBuilder sorting(geo, lidar, f, 0);
      HeightMeasurementBuilder streaming(geo, lidar, f,
                                         HeightMeasurementBuilder::kDefaultMaxScratchCells, 0);
      for (const auto& [beams, firings] : shapes) {
        const PointCloud rising = organised_scan(rng, beams, firings);
        const Eigen::Quaterniond q(g(rng), g(rng), g(rng), g(rng));
        const Pose pose =
            make_pose(q.normalized().toRotationMatrix(), {50 * u(rng), 50 * u(rng), 2 * u(rng)});
        const double z0 = pose.translation().z();
        const auto map_height = [z0](CellIndex i) { return hashed_map_height(i, z0); };
        const auto reverse = [](std::size_t, auto a, auto b) { std::reverse(a, b); };
        const auto shuffle = [&rng](std::size_t, auto a, auto b) { std::shuffle(a, b, rng); };
        const auto mixed = [](std::size_t firing, auto a, auto b) {
          if (firing % 3 == 1) std::reverse(a, b);
        };
        const PointCloud falling = reorder_firings(rising, reverse);
        const PointCloud shuffled = reorder_firings(rising, shuffle);
        const PointCloud mixed_order = reorder_firings(rising, mixed);
        const PointCloud rising_by_ring = ring_major(rising);
        const PointCloud shuffled_by_ring = ring_major(shuffled);
        for (const PointCloud* cloud :
             {&rising, &falling, &shuffled, &mixed_order, &rising_by_ring, &shuffled_by_ring}) {
          SCOPED_TRACE(testing::Message() << "res " << res << " margin " << margin << ", " << beams
                                          << " x " << firings);
          const MeasurementBatch want = brute_force(*cloud, pose, geo, lidar, f, map_height);
          expect_matches_brute_force(dense.build(*cloud, pose, map_height), want);
          expect_matches_brute_force(sorting.build(*cloud, pose, map_height), want);
          expect_matches_brute_force(streaming.build(*cloud, pose, map_height), want);
          (beams <= 128 ? dropped_in_lanes : dropped_counting) += want.stats.over_free_space;
          used += want.stats.points_used;
        }
      }
    }
  }
  EXPECT_GT(dropped_in_lanes, 100u);
  EXPECT_GT(dropped_counting, 100u);
  EXPECT_GT(used, 1000u);
}

TEST(HeightMeasurementBuilder, OrganisedScanMustHoldWholeFirings) {
  SurfaceFilterConfig f;
  f.free_space_below = FreeSpaceBelowTest{};
  HeightMeasurementBuilder builder(MapGeometry(0.1), LidarNoiseModel{}, f);
  PointCloud cloud;
  cloud.points.assign(10, Eigen::Vector3f(2.0f, 0.0f, -0.5f));
  cloud.layout = {3, ScanLayout::Order::kFiringMajor};
  EXPECT_THROW(builder.build(cloud, Pose::Identity()), std::invalid_argument);
  cloud.layout.beams = 5;
  EXPECT_EQ(builder.build(cloud, Pose::Identity()).stats.points_used, 10u);
  // An empty cloud holds no firing, which is no contradiction.
  cloud.points.clear();
  EXPECT_EQ(builder.build(cloud, Pose::Identity()).stats.points_in, 0u);
}

TEST(HeightMeasurementBuilder, CeilingBeyondACrestIsDroppedByTheRayBelowIt) {
  // One firing of a lidar 0.6 m above a floor that falls away at 8 degrees from x = 0, under a
  // ceiling 3.6 m above the floor. The beam 15 degrees down meets the floor at
  // d = 0.6 / (tan 15 - tan 8) = 4.69 m; the beam 1 degree up meets the ceiling at
  // d = 3.0 / (tan 8 + tan 1) = 19.04 m, 0.33 m above the sensor: below the clearance (base + 1.5
  // m), and the floor under it is 2.68 m below the base, so tests (a)-(c) keep it. The beam
  // 9 degrees down would meet the floor at 33 m, beyond the 30 m range: no return, delivered
  // at 60 m. It passes 3.3 m below the ceiling point, which test (d) drops.
  const double deg = std::numbers::pi / 180.0;
  const double t8 = std::tan(8 * deg);
  const auto beam = [deg](double elevation_deg, double range) {
    const double e = elevation_deg * deg;
    return Eigen::Vector3f(static_cast<float>(range * std::cos(e)), 0.0f,
                           static_cast<float>(range * std::sin(e)));
  };
  const double d_floor = 0.6 / (std::tan(15 * deg) - t8);
  const double d_ceiling = 3.0 / (t8 + std::tan(1 * deg));
  PointCloud cloud;
  cloud.points.push_back(beam(-15, d_floor / std::cos(15 * deg)));
  cloud.points.push_back(beam(1, d_ceiling / std::cos(1 * deg)));
  const Eigen::Vector3f no_return = beam(-9, 60.0);
  SurfaceFilterConfig f;
  f.sensor_height_m = 0.6;
  f.free_space_below = FreeSpaceBelowTest{1024, 0.5};
  LidarNoiseModel lidar;
  lidar.max_range_m = 30.0;
  const Pose pose = make_pose(Eigen::Matrix3d::Identity(), {0.0, 0.0, 0.6});
  HeightMeasurementBuilder builder(MapGeometry(0.1), lidar, f);
  {
    // Without the no-return beam the ceiling is kept: nothing shows the space under it free.
    const MeasurementBatch& out = builder.build(cloud, pose);
    EXPECT_EQ(out.stats.over_free_space, 0u);
    ASSERT_EQ(out.measurements.size(), 2u);
    EXPECT_NEAR(out.measurements.back().measurement.height, 0.6 + d_ceiling * std::tan(1 * deg),
                1e-4);
  }
  cloud.points.push_back(no_return);
  const MeasurementBatch& out = builder.build(cloud, pose);
  EXPECT_EQ(out.stats.over_free_space, 1u);
  EXPECT_EQ(out.stats.out_of_range, 1u);
  EXPECT_EQ(out.stats.points_used, 1u);
  ASSERT_EQ(out.measurements.size(), 1u);
  EXPECT_NEAR(out.measurements[0].measurement.height, -d_floor * t8, 1e-4);
  // In another column the same beam shows nothing about the ceiling.
  cloud.points.back() = Eigen::AngleAxisf(0.01f, Eigen::Vector3f::UnitZ()) * no_return;
  EXPECT_EQ(builder.build(cloud, pose).stats.over_free_space, 0u);
  // Nor when it passes less than the gap below it.
  f.free_space_below->gap_m = 3.5;
  HeightMeasurementBuilder wide_gap(MapGeometry(0.1), lidar, f);
  cloud.points.back() = no_return;
  EXPECT_EQ(wide_gap.build(cloud, pose).stats.over_free_space, 0u);
}

TEST(HeightMeasurementBuilder, FreeSpaceColumnsAtTheirBoundariesAreTheDefinition) {
  // A point (2 m out, 0.5 m up) well inside column c, and a farther, lower ray (5 m out, 1 m
  // down) at a column boundary give or take a few ulps: the point is dropped exactly when the
  // ray lies in its column by the definition, floor(atan2(y, x) * columns / 2 pi + 0.5) mod
  // columns, over the float coordinates. The builder computes the angle by a series and checks
  // the points near a boundary with atan2: a column off by one would change the verdict.
  LidarNoiseModel lidar;
  lidar.min_range_m = 0.5;
  lidar.max_range_m = 30.0;
  const Pose pose = make_pose(Eigen::Matrix3d::Identity(), {0.0, 0.0, 0.6});
  std::mt19937_64 rng(20261224);
  int dropped = 0, kept = 0;
  for (const int columns : {1, 2, 7, 1000, 1024, 4096, 1 << 20, 1 << 24}) {
    SurfaceFilterConfig f;
    f.sensor_height_m = 0.6;
    f.free_space_below = FreeSpaceBelowTest{columns, 0.5};
    HeightMeasurementBuilder builder(MapGeometry(0.1), lidar, f);
    const double width = 2.0 * std::numbers::pi / columns;
    std::uniform_int_distribution<int> pick(0, columns - 1);
    const auto column_of = [&](const Eigen::Vector3f& p) {
      const double u =
          std::atan2(static_cast<double>(p.y()), static_cast<double>(p.x())) / width + 0.5;
      return ((static_cast<long long>(std::floor(u)) % columns) + columns) % columns;
    };
    // Each build walks every column: few trials where there are millions.
    const int trials = columns > 4096 ? 4 : 40;
    for (int trial = 0; trial < trials; ++trial) {
      const int c = trial < 4 ? (columns - trial % 2 * 1) % columns : pick(rng);
      const double boundary = (c - 0.5) * width;
      for (const double offset : {-1e-6, -1e-9, -1e-12, 0.0, 1e-12, 1e-9, 1e-6}) {
        for (const int ulps : {-2, -1, 0, 1, 2}) {
          const double a = boundary + offset;
          Eigen::Vector3f ray(static_cast<float>(5.0 * std::cos(a)),
                              static_cast<float>(5.0 * std::sin(a)), -1.0f);
          float& moved = trial % 2 == 0 ? ray.x() : ray.y();
          for (int u = 0; u < std::abs(ulps); ++u) {
            moved = std::nextafter(moved, ulps > 0 ? 1e9f : -1e9f);
          }
          const double inside = boundary + (columns == 1 ? 0.5 : 0.7) * width;
          const Eigen::Vector3f point(static_cast<float>(2.0 * std::cos(inside)),
                                      static_cast<float>(2.0 * std::sin(inside)), 0.5f);
          PointCloud cloud;
          cloud.points = {point, ray};
          const bool same = column_of(point) == column_of(ray);
          EXPECT_EQ(builder.build(cloud, pose).stats.over_free_space, same ? 1u : 0u)
              << columns << " columns, column " << c << ", offset " << offset << ", " << ulps
              << " ulps";
          (same ? dropped : kept) += 1;
        }
      }
    }
  }
  // Both verdicts occur, so the boundaries were met from both sides.
  EXPECT_GT(dropped, 100);
  EXPECT_GT(kept, 100);
}

TEST(HeightMeasurementBuilder, FreeSpaceTestKeepsWallsAndFloor) {
  // A flat floor 0.6 m below the sensor and a round wall 5 m away, seen by a 16-beam firing in
  // each of 64 columns: every beam ends on the floor or on the wall, so no ray passes under a
  // point and test (d) drops nothing. With range noise (up to 4 cm either way) a lower beam on
  // the wall can reach a little farther than the beams above it: a reach margin beyond the
  // noise (0.1 m) still drops nothing; without one (the default) points more than the gap
  // above such a beam go, but never a point within the gap of the wall's lowest one, so in
  // every column the wall stays at least 0.5 m high (its lowest beam, -5 degrees, meets it
  // 0.16 m above the floor, and the beams 2 and 4 degrees above that are kept).
  const double deg = std::numbers::pi / 180.0;
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> noise(-0.04, 0.04);
  const auto firing = [&](bool noisy) {
    PointCloud cloud;
    for (int a = 0; a < 64; ++a) {
      const double az = 2.0 * std::numbers::pi * a / 64;
      for (int b = 0; b < 16; ++b) {
        const double e = (-15.0 + 2.0 * b) * deg;
        const Eigen::Vector3d dir(std::cos(e) * std::cos(az), std::cos(e) * std::sin(az),
                                  std::sin(e));
        const double to_floor = dir.z() < 0 ? -0.6 / dir.z() : kInf;
        const double to_wall = 5.0 / std::cos(e);
        const double r = std::min(to_floor, to_wall) + (noisy ? noise(rng) : 0.0);
        cloud.points.push_back((dir * r).cast<float>());
      }
    }
    return cloud;
  };
  SurfaceFilterConfig f;
  f.sensor_height_m = 0.6;
  f.free_space_below = FreeSpaceBelowTest{64, 0.5};
  HeightMeasurementBuilder exact(MapGeometry(0.1), LidarNoiseModel{}, f);
  const PointCloud clean = firing(false);
  const MeasurementBatch& out = exact.build(clean, Pose::Identity());
  EXPECT_EQ(out.stats.over_free_space, 0u);
  // The wall above the clearance (base + 1.5 m) goes to test (a); everything else is used.
  EXPECT_GT(out.stats.above_clearance, 0u);
  EXPECT_EQ(out.stats.points_used + out.stats.above_clearance, clean.size());

  const PointCloud noisy = firing(true);
  f.free_space_below->reach_margin_m = 0.1;
  HeightMeasurementBuilder with_margin(MapGeometry(0.1), LidarNoiseModel{}, f);
  EXPECT_EQ(with_margin.build(noisy, Pose::Identity()).stats.over_free_space, 0u);

  // Column by column, in one cell 100 m wide, whose measurement is the highest point kept.
  f.free_space_below->reach_margin_m = 0.0;
  HeightMeasurementBuilder no_margin(MapGeometry(100.0), LidarNoiseModel{}, f);
  std::size_t dropped = 0;
  for (std::size_t a = 0; a < 64; ++a) {
    PointCloud column;
    column.points.assign(noisy.points.begin() + static_cast<std::ptrdiff_t>(16 * a),
                         noisy.points.begin() + static_cast<std::ptrdiff_t>(16 * a + 16));
    const MeasurementBatch& out_a = no_margin.build(column, Pose::Identity());
    dropped += out_a.stats.over_free_space;
    ASSERT_FALSE(out_a.measurements.empty());
    EXPECT_GE(out_a.measurements.front().measurement.height, -0.6 + 0.5) << a;
  }
  EXPECT_GT(dropped, 0u);
}

// ---------------------------------------------------------------------------------------------
// Bad input

TEST(HeightMeasurementBuilder, AllPointsAtTheSensorOriginAreOutOfRange) {
  // A driver that reports "no return" as (0, 0, 0): every point is closer than min range.
  HeightMeasurementBuilder builder{MapGeometry(0.1)};
  PointCloud cloud;
  cloud.points.assign(5000, Eigen::Vector3f::Zero());
  const MeasurementBatch& out =
      builder.build(cloud, make_pose(Eigen::Matrix3d::Identity(), {12.0, -3.0, 0.3}));
  EXPECT_EQ(out.stats.out_of_range, 5000u);
  EXPECT_TRUE(out.measurements.empty());
}

TEST(HeightMeasurementBuilder, PointsKilometresAwayAreOutOfRange) {
  HeightMeasurementBuilder builder{MapGeometry(0.1)};
  PointCloud cloud;
  cloud.points = {
      {2000.0f, 0.0f, -0.3f}, {0.0f, -1e6f, 0.0f}, {3e38f, 3e38f, 0.0f}, {2.0f, 0.0f, -0.3f}};
  const MeasurementBatch& out = builder.build(cloud, Pose::Identity());
  EXPECT_EQ(out.stats.out_of_range, 3u);
  ASSERT_EQ(out.measurements.size(), 1u);
  EXPECT_EQ(out.measurements[0].index, (CellIndex{20, 0}));
}

// A random cloud over a few metres, with every kind of dropped point.
PointCloud mixed_cloud(std::size_t n, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> xy(-6.0f, 6.0f), z(-0.6f, 1.6f);
  std::uniform_int_distribution<int> kind(0, 19);
  PointCloud cloud;
  cloud.points.reserve(n);
  for (std::size_t k = 0; k < n; ++k) {
    switch (kind(rng)) {
      case 0:
        cloud.points.emplace_back(kNanF, 0.0f, 0.0f);
        break;
      case 1:
        cloud.points.emplace_back(0.0f, 0.0f, 0.0f);
        break;
      default:
        cloud.points.emplace_back(xy(rng), xy(rng), z(rng));
    }
  }
  return cloud;
}

TEST(HeightMeasurementBuilder, StreamedCloudsGiveTheCopyingPathsResult) {
  const MapGeometry g(0.05);
  SurfaceFilterConfig f;
  f.cell_gap_m = 0.2;
  f.map_gap_m = 0.3;
  map::DenseGrid prior(g);
  for (int i = -40; i < 40; i += 3) {
    for (int j = -40; j < 40; j += 2) prior.set({i, j}, {0.1f * static_cast<float>(i % 5), 0.01f});
  }
  const PointCloud cloud = mixed_cloud(60000, 7);
  const Pose pose = make_pose(rodrigues({0.1, 0.2, 1.0}, 0.7), {0.4, -0.2, 0.5});
  HeightMeasurementBuilder copying(g, LidarNoiseModel{}, f);
  HeightMeasurementBuilder streaming(g, LidarNoiseModel{}, f,
                                     HeightMeasurementBuilder::kDefaultMaxScratchCells, 1000);
  const MeasurementBatch want = copying.build(cloud, pose, prior);
  EXPECT_GT(want.stats.above_cell_floor, 0u);
  EXPECT_GT(want.stats.above_map_surface, 0u);
  expect_same_bits(streaming.build(cloud, pose, prior), want);
  // Twice: the scratch grid is clean between calls.
  expect_same_bits(streaming.build(cloud, pose, prior), want);
  // A box too large for the grid falls back to sorting, with the same result.
  HeightMeasurementBuilder sparse(g, LidarNoiseModel{}, f, 100, 1000);
  expect_same_bits(sparse.build(cloud, pose, prior), want);
}

// Peak resident memory of this process, bytes (Linux), or -1.
long peak_rss_bytes() {
  std::FILE* f = std::fopen("/proc/self/status", "r");
  if (f == nullptr) return -1;
  char line[256];
  long kb = -1;
  while (std::fgets(line, sizeof line, f) != nullptr) {
    if (std::sscanf(line, "VmHWM: %ld kB", &kb) == 1) break;
  }
  std::fclose(f);
  return kb < 0 ? -1 : kb * 1024;
}

TEST(HeightMeasurementBuilder, TenMillionPointCloudIsMeasuredInBoundedMemory) {
  // A 24 m x 24 m floor at z = 0 seen from 1 m up, 10 million points: 4 a cell on average at
  // 7.5 cm it is about 100 a cell, and every cell's measurement is the floor height exactly (closed
  // form).
  const MapGeometry g(0.075);
  HeightMeasurementBuilder builder(g, LidarNoiseModel{}, no_surface_filter());
  constexpr std::size_t kPoints = 10'000'000;
  PointCloud cloud;
  cloud.points.reserve(kPoints);
  // A 3200 x 3125 lattice, 10 x 9.77 points a cell.
  for (int a = 0; a < 3200; ++a) {
    for (int b = 0; b < 3125; ++b) {
      cloud.points.emplace_back(-12.0f + (static_cast<float>(a) + 0.5f) * (24.0f / 3200.0f),
                                -12.0f + (static_cast<float>(b) + 0.5f) * (24.0f / 3125.0f), -1.0f);
    }
  }
  ASSERT_EQ(cloud.size(), kPoints);
  const long before = peak_rss_bytes();
  const MeasurementBatch& out =
      builder.build(cloud, make_pose(Eigen::Matrix3d::Identity(), {0.0, 0.0, 1.0}));
  const long after = peak_rss_bytes();
  EXPECT_EQ(out.stats.points_in, kPoints);
  EXPECT_EQ(out.stats.points_used + out.stats.out_of_range, kPoints);
  EXPECT_EQ(out.stats.out_of_range, 0u);
  // 320 x 320 cells, every one hit.
  EXPECT_EQ(out.measurements.size(), 320u * 320u);
  for (const auto& m : out.measurements) ASSERT_EQ(m.measurement.height, 0.0f);
  if (before > 0 && after > 0) {
    // A copy of every point would be 240 MB; the grid and the cell records are a few MB.
    EXPECT_LT(after - before, 64L << 20) << "peak RSS grew by " << (after - before) << " bytes";
  }
}

TEST(HeightMeasurementBuilder, SkipsAndCountsNonFinitePoints) {
  HeightMeasurementBuilder builder{MapGeometry(0.1)};
  PointCloud cloud;
  cloud.points = {{1.05f, 0.05f, 0.0f}, {kNanF, 0.0f, 0.0f},   {2.0f, kInfF, 0.0f},
                  {2.0f, 0.5f, -kInfF}, {kNanF, kNanF, kNanF}, {3.05f, 0.05f, 0.0f}};
  const MeasurementBatch& out = builder.build(cloud, Pose::Identity());
  EXPECT_EQ(out.stats.points_in, 6u);
  EXPECT_EQ(out.stats.non_finite, 4u);
  EXPECT_EQ(out.stats.points_used, 2u);
  ASSERT_EQ(out.measurements.size(), 2u);
  EXPECT_EQ(out.measurements[0].index, (CellIndex{10, 0}));
  EXPECT_EQ(out.measurements[1].index, (CellIndex{30, 0}));
  for (const auto& m : out.measurements) EXPECT_TRUE(map::is_valid(m.measurement));
}

TEST(HeightMeasurementBuilder, DropsAndCountsPointsOutsideSensorRange) {
  HeightMeasurementBuilder builder(MapGeometry(0.1), RgbdNoiseModel{}, no_surface_filter());
  PointCloud cloud;
  // Ranges 0.1 (too close), 0.25, 5, 9.5, 10.5 and 40 (too far): D435 keeps [0.2, 10].
  cloud.points = {{0.1f, 0.0f, 0.0f}, {0.0f, 0.25f, 0.0f}, {3.0f, 4.0f, 0.0f},
                  {0.0f, 0.0f, 9.5f}, {10.5f, 0.0f, 0.0f}, {0.0f, -40.0f, 0.0f}};
  const MeasurementBatch& out = builder.build(cloud, Pose::Identity());
  EXPECT_EQ(out.stats.out_of_range, 3u);
  EXPECT_EQ(out.stats.cells_measured, 3u);
}

TEST(HeightMeasurementBuilder, CountsPointsBeyondTheIndexRange) {
  // The sensor stands 1 m short of the last addressable cell (i = INT32_MAX covers up to
  // 2^31 * 0.075 m); of its points at x = 0.55, 0.75, 1.25, 1.5, 2.5 ahead, three lie beyond.
  const double res = 0.075;
  const double edge = 2147483648.0 * res;
  HeightMeasurementBuilder builder{MapGeometry(res)};
  PointCloud cloud;
  for (float x : {0.55f, 0.75f, 1.25f, 1.5f, 2.5f}) cloud.points.emplace_back(x, 0.3f, 0.0f);
  const MeasurementBatch& ahead =
      builder.build(cloud, make_pose(Eigen::Matrix3d::Identity(), {edge - 1.0, 0.0, 0.5}));
  EXPECT_EQ(ahead.stats.outside_map, 3u);
  ASSERT_EQ(ahead.measurements.size(), 2u);
  EXPECT_EQ(ahead.measurements[0].index.i,
            static_cast<std::int32_t>(std::floor((edge - 1.0 + 0.55) / res)));
  EXPECT_EQ(ahead.measurements[1].index.i,
            static_cast<std::int32_t>(std::floor((edge - 1.0 + 0.75) / res)));

  // Same at the negative end (i = INT32_MIN is the first addressable cell), looking back.
  const MeasurementBatch& behind = builder.build(
      cloud, make_pose(rodrigues({0, 0, 1}, std::numbers::pi), {-edge + 1.0, 0.0, 0.5}));
  EXPECT_EQ(behind.stats.outside_map, 3u);
  ASSERT_EQ(behind.measurements.size(), 2u);
  EXPECT_LT(behind.measurements[0].index.i, -2147483000);
}

TEST(HeightMeasurementBuilder, HugeCellBoxFallsBackToSorting) {
  // 0.1 mm cells and points 200 km apart: the box has ~4e9 x 4e9 cells, more than 64 bits can
  // count. The builder must neither overflow nor try to allocate it.
  LidarNoiseModel far;
  far.max_range_m = 1e6;
  HeightMeasurementBuilder builder(MapGeometry(1e-4), far);
  PointCloud cloud;
  for (float x : {-2e5f, 2e5f}) {
    for (float y : {-2e5f, 2e5f}) cloud.points.emplace_back(x, y, 0.0f);
  }
  const MeasurementBatch& out = builder.build(cloud, Pose::Identity());
  ASSERT_EQ(out.measurements.size(), 4u);
  EXPECT_TRUE(sorted_strictly(out.measurements));
  EXPECT_LT(out.measurements.front().index.i, -1999000000);
  EXPECT_GT(out.measurements.back().index.j, 1999000000);
}

TEST(HeightMeasurementBuilder, HeightsBeyondFloatAreOutsideTheMap) {
  HeightMeasurementBuilder builder(MapGeometry(0.1), RgbdNoiseModel{}, no_surface_filter());
  PointCloud cloud;
  cloud.points = {{1.05f, 0.05f, 0.0f}};
  const MeasurementBatch& out =
      builder.build(cloud, make_pose(Eigen::Matrix3d::Identity(), {0.0, 0.0, 1e39}));
  EXPECT_EQ(out.stats.outside_map, 1u);
  EXPECT_TRUE(out.measurements.empty());
}

TEST(HeightMeasurementBuilder, RejectsInvalidPoseWithReason) {
  HeightMeasurementBuilder builder{MapGeometry(0.1)};
  PointCloud cloud;
  cloud.points = {{1.0f, 0.0f, 0.0f}};
  Pose bad = Pose::Identity();
  bad.translation().x() = std::numeric_limits<double>::quiet_NaN();
  try {
    builder.build(cloud, bad);
    FAIL() << "a NaN pose was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("not finite"), std::string::npos) << e.what();
  }
  bad = Pose::Identity();
  bad.linear() *= 2.0;
  try {
    builder.build(cloud, bad);
    FAIL() << "a scaled rotation was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("orthonormal"), std::string::npos) << e.what();
  }
  // The builder still works afterwards.
  EXPECT_EQ(builder.build(cloud, Pose::Identity()).measurements.size(), 1u);
}

TEST(HeightMeasurementBuilder, RejectsBadConfig) {
  const MapGeometry geo(0.1);
  RgbdNoiseModel silent;
  silent.sigma0_m = silent.k_per_m = 0.0;
  EXPECT_THROW(HeightMeasurementBuilder(geo, silent), std::invalid_argument);
  SurfaceFilterConfig f;
  f.clearance_m = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(HeightMeasurementBuilder(geo, {}, f), std::invalid_argument);
  f = {};
  f.cell_gap_m = -0.1;
  EXPECT_THROW(HeightMeasurementBuilder(geo, {}, f), std::invalid_argument);
  f = {};
  f.sensor_height_m = kInf;
  EXPECT_THROW(HeightMeasurementBuilder(geo, {}, f), std::invalid_argument);
  EXPECT_THROW(HeightMeasurementBuilder(geo, {}, {}, -1), std::invalid_argument);
  f = {};
  f.free_space_below = FreeSpaceBelowTest{0, 0.5};
  EXPECT_THROW(HeightMeasurementBuilder(geo, {}, f), std::invalid_argument);
  f.free_space_below = FreeSpaceBelowTest{1024, std::numeric_limits<double>::quiet_NaN()};
  EXPECT_THROW(HeightMeasurementBuilder(geo, {}, f), std::invalid_argument);
  f.free_space_below = FreeSpaceBelowTest{1024, -0.5};
  EXPECT_THROW(HeightMeasurementBuilder(geo, {}, f), std::invalid_argument);
  f.free_space_below = FreeSpaceBelowTest{1024, 0.5, -0.1};
  EXPECT_THROW(HeightMeasurementBuilder(geo, {}, f), std::invalid_argument);
  // The gaps default to the clearance.
  f = {};
  f.clearance_m = 1.1;
  EXPECT_DOUBLE_EQ(f.effective_cell_gap_m(), 1.1);
  EXPECT_DOUBLE_EQ(f.effective_map_gap_m(), 1.1);
  EXPECT_EQ(f.validation_error(), std::nullopt);
}

TEST(HeightMeasurementBuilder, EmptyCloudGivesNothing) {
  HeightMeasurementBuilder builder{MapGeometry(0.1)};
  const MeasurementBatch& out = builder.build(PointCloud{}, Pose::Identity());
  EXPECT_TRUE(out.measurements.empty());
  EXPECT_EQ(out.stats, MeasurementStats{});
}

// ---------------------------------------------------------------------------------------------
// Determinism

TEST(HeightMeasurementBuilder, OutputOrderIsDeterministic) {
  std::mt19937_64 rng(7);
  const MapGeometry geo(0.075);
  const RandomCase c = random_case(rng, 20000);
  HeightMeasurementBuilder builder(geo);
  const MeasurementBatch first = builder.build(c.cloud, c.pose);
  ASSERT_GT(first.measurements.size(), 1000u);
  EXPECT_TRUE(sorted_strictly(first.measurements));

  // Point order does not matter, down to the bits.
  PointCloud shuffled = c.cloud;
  std::shuffle(shuffled.points.begin(), shuffled.points.end(), rng);
  expect_same_bits(builder.build(shuffled, c.pose), first);
  // Nor which path, nor whether the builder is fresh or has seen another cloud.
  HeightMeasurementBuilder sorting(geo, {}, {}, 0);
  expect_same_bits(sorting.build(shuffled, c.pose), first);
  const RandomCase other = random_case(rng, 5000);
  builder.build(other.cloud, other.pose);
  expect_same_bits(builder.build(c.cloud, c.pose), first);
}

}  // namespace
}  // namespace burrow::sensor
