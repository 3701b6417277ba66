#include "burrow/mapping/elevation_mapper.h"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <vector>

#include "burrow/map/checksum.h"
#include "burrow/map/elevation_map.h"
#include "burrow/map/fusion.h"
#include "burrow/map/storage_kind.h"
#include "burrow/sensor/cloud_to_measurements.h"

namespace burrow::mapping {
namespace {

// A floor with a step and a wall ahead, seen from 0.3 m above the floor at (x, y): points in
// the sensor frame.
sensor::PointCloud floor_cloud(double x, double y) {
  sensor::PointCloud c;
  for (double dx = -3.0; dx <= 3.0; dx += 0.031) {
    for (double dy = -3.0; dy <= 3.0; dy += 0.037) {
      const double wx = x + dx, wy = y + dy;
      const double ground = wx > 4.0 ? 0.2 : 0.05 * std::sin(wy);
      c.points.emplace_back(static_cast<float>(dx), static_cast<float>(dy),
                            static_cast<float>(ground - 0.3));
    }
  }
  for (double z = 0.0; z < 1.0; z += 0.02) {
    for (double dy = -2.0; dy <= 2.0; dy += 0.02) {
      c.points.emplace_back(static_cast<float>(6.0 - x), static_cast<float>(dy),
                            static_cast<float>(z - 0.3));
    }
  }
  return c;
}

sensor::Pose pose_at(double x, double y) {
  sensor::Pose p = sensor::Pose::Identity();
  p.translation() = Eigen::Vector3d(x, y, 0.3);
  return p;
}

MapperConfig test_config(map::StorageKind kind = map::StorageKind::kTiled) {
  MapperConfig c;
  c.storage = kind;
  c.window.half_extent_m = 4.0;
  c.fusion.conflict_sigmas = 3.0;
  return c;
}

constexpr double kPath[][2] = {{0.0, 0.0}, {0.5, 0.1}, {1.0, 0.3}, {1.6, 0.2}, {2.2, -0.2}};

TEST(ElevationMapper, IsTheWindowTheBuilderAndTheFusionByHand) {
  // The reference: the three steps written out on a concrete storage.
  const MapperConfig config = test_config();
  map::TiledTree reference(map::MapGeometry(config.resolution_m), config.window);
  sensor::HeightMeasurementBuilder builder(reference.geometry(), config.noise,
                                           config.surface_filter);
  ElevationMapper mapper(config);
  double t = 0.0;
  for (const auto& xy : kPath) {
    const sensor::PointCloud cloud = floor_cloud(xy[0], xy[1]);
    reference.update_window(reference.geometry().index_of(xy[0], xy[1]));
    const auto& batch = builder.build(cloud, pose_at(xy[0], xy[1]), reference);
    map::fuse_cloud(reference, batch.measurements, config.fusion);
    ASSERT_TRUE(mapper.integrate(cloud, pose_at(xy[0], xy[1]), std::nullopt, t).accepted());
    EXPECT_EQ(mapper.last_measurements().size(), batch.measurements.size());
    t += 0.2;
  }
  EXPECT_GT(reference.known_cells(), 5000u);
  EXPECT_EQ(mapper.map().known_cells(), reference.known_cells());
  EXPECT_EQ(map::content_checksum(mapper.map()), map::content_checksum(reference));
  EXPECT_EQ(mapper.map().window(), reference.window());
  EXPECT_EQ(mapper.map().kind(), map::StorageKind::kTiled);
}

TEST(ElevationMapper, EveryStorageGivesTheSameMap) {
  std::vector<std::uint64_t> sums;
  for (const map::StorageKind kind :
       {map::StorageKind::kTiled, map::StorageKind::kGrid, map::StorageKind::kQuadtree,
        map::StorageKind::kCachedQuadtree}) {
    ElevationMapper mapper(test_config(kind));
    double t = 0.0;
    for (const auto& xy : kPath) {
      mapper.integrate(floor_cloud(xy[0], xy[1]), pose_at(xy[0], xy[1]), std::nullopt, t);
      t += 0.2;
    }
    EXPECT_EQ(mapper.map().kind(), kind);
    sums.push_back(map::content_checksum(mapper.map()));
  }
  for (const std::uint64_t s : sums) EXPECT_EQ(s, sums.front());
}

TEST(ElevationMapper, ARefusedPoseChangesNothing) {
  ElevationMapper mapper(test_config());
  ASSERT_TRUE(mapper.integrate(floor_cloud(0, 0), pose_at(0, 0), std::nullopt, 0.0).accepted());
  const std::uint64_t before = map::content_checksum(mapper.map());
  const map::CellBox window = mapper.map().window();
  sensor::Pose nan_pose = pose_at(1, 0);
  nan_pose.translation().y() = std::nan("");
  EXPECT_EQ(mapper.integrate(floor_cloud(1, 0), nan_pose, std::nullopt, 0.2).verdict,
            sensor::PoseVerdict::kInvalidPose);
  // A robot position that is not finite is as bad as the sensor pose.
  EXPECT_EQ(mapper.integrate(floor_cloud(1, 0), pose_at(1, 0), map::Point2{std::nan(""), 0.0}, 0.4)
                .verdict,
            sensor::PoseVerdict::kInvalidPose);
  // Back in time.
  EXPECT_FALSE(mapper.integrate(floor_cloud(1, 0), pose_at(1, 0), std::nullopt, -1.0).accepted());
  EXPECT_TRUE(mapper.last_measurements().empty());
  EXPECT_EQ(map::content_checksum(mapper.map()), before);
  EXPECT_EQ(mapper.map().window(), window);
  EXPECT_EQ(mapper.pose_guard().stats().rejected(), 3);
}

TEST(ElevationMapper, TheWindowFollowsTheRobotNotTheSensor) {
  ElevationMapper mapper(test_config());
  mapper.integrate(floor_cloud(0, 0), pose_at(0, 0), map::Point2{2.0, 1.0}, 0.0);
  const map::MapGeometry& g = mapper.map().geometry();
  EXPECT_TRUE(mapper.map().window().contains(g.index_of(2.0 + 3.9, 1.0)));
  EXPECT_FALSE(mapper.map().window().contains(g.index_of(-2.5, 0.0)));
}

TEST(ElevationMapper, GoesOnMappingIntoAGivenMap) {
  ElevationMapper first(test_config());
  first.integrate(floor_cloud(0, 0), pose_at(0, 0), std::nullopt, 0.0);
  ElevationMapper second(test_config(map::StorageKind::kGrid), first.map());
  EXPECT_EQ(second.config().storage, map::StorageKind::kTiled);  // the given map's kind
  second.integrate(floor_cloud(1, 0), pose_at(1, 0), std::nullopt, 0.2);
  first.integrate(floor_cloud(1, 0), pose_at(1, 0), std::nullopt, 0.2);
  EXPECT_EQ(map::content_checksum(second.map()), map::content_checksum(first.map()));
}

TEST(ElevationMapper, BadConfigsAndMapsAreRefused) {
  MapperConfig c = test_config();
  c.resolution_m = 0.0;
  EXPECT_THROW(ElevationMapper{c}, std::invalid_argument);
  c = test_config();
  c.storage = static_cast<map::StorageKind>(17);
  EXPECT_THROW(ElevationMapper{c}, std::invalid_argument);
  c = test_config();
  c.fusion.conflict_sigmas = -1.0;
  EXPECT_THROW(ElevationMapper{c}, std::invalid_argument);
  c = test_config();
  c.window.half_extent_m = std::nan("");
  EXPECT_THROW(ElevationMapper{c}, std::invalid_argument);
  c = test_config();
  c.surface_filter.sensor_height_m = std::numeric_limits<double>::infinity();
  EXPECT_THROW(ElevationMapper{c}, std::invalid_argument);
  // A map of another resolution.
  EXPECT_THROW(ElevationMapper(test_config(),
                               map::ElevationMap(map::StorageKind::kTiled, map::MapGeometry(0.1))),
               std::invalid_argument);
}

TEST(ElevationMap, AStorageKindOutsideTheEnumIsAnError) {
  const auto bad = static_cast<map::StorageKind>(5);
  EXPECT_THROW(map::ElevationMap{bad}, std::invalid_argument);
  EXPECT_THROW(map::storage_name(bad), std::invalid_argument);
  EXPECT_THROW(map::with_storage(bad, map::MapGeometry(), {}, [](auto&) { return 0; }),
               std::invalid_argument);
  for (const std::string_view name : map::kStorageNames) {
    const map::StorageKind kind = map::parse_storage_kind(name);
    EXPECT_EQ(map::ElevationMap(kind).kind(), kind);
    EXPECT_EQ(map::storage_name(kind), name);
  }
}

TEST(ElevationMap, AnswersAsItsStorage) {
  map::TiledTree tree(map::MapGeometry(0.1));
  tree.set({3, 4}, map::Cell{1.5f, 0.01f});
  tree.set({-7, 2}, map::Cell{-0.5f, 0.02f});
  const map::ElevationMap m(tree);
  EXPECT_EQ(m.kind(), map::StorageKind::kTiled);
  EXPECT_EQ(m.known_cells(), 2u);
  EXPECT_TRUE(m.is_known({3, 4}));
  EXPECT_FALSE(m.is_known({3, 5}));
  ASSERT_TRUE(m.find({-7, 2}).has_value());
  EXPECT_EQ(m.find({-7, 2})->height, -0.5f);
  EXPECT_EQ(m.known_bounds(), tree.known_bounds());
  EXPECT_EQ(m.memory().bytes, m.as<map::TiledTree>().memory().bytes);
  EXPECT_EQ(m.memory().known_cells, 2u);
  EXPECT_EQ(map::content_checksum(m), map::content_checksum(tree));
  EXPECT_EQ(m.geometry().resolution(), 0.1);
  EXPECT_EQ(&m.as<map::TiledTree>(), &m.as<map::TiledTree>());
  EXPECT_THROW((void)m.as<map::DenseGrid>(), std::bad_variant_access);
  map::TiledTreeOptions quantised;
  quantised.quantised = true;
  EXPECT_EQ(map::ElevationMap(map::TiledTree(map::MapGeometry(), {}, quantised)).kind(),
            map::StorageKind::kTiledQuantised);
}

}  // namespace
}  // namespace burrow::mapping
