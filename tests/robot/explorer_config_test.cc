#include "burrow/robot/explorer_config.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

#include "burrow/robot/robot_profile.h"
#include "burrow/robot/sensor_models.h"

namespace burrow::robot {
namespace {

TEST(ExplorerConfig, WindowIsWhatTheSensorSeesCappedAtTenMetresPlusTwo) {
  EXPECT_DOUBLE_EQ(window_half_extent(5.0), 7.0);
  EXPECT_DOUBLE_EQ(window_half_extent(10.0), 12.0);
  EXPECT_DOUBLE_EQ(window_half_extent(30.0), 12.0);
  // The 30 m lidar and the 10 m camera both get the capped window; a shorter noise model's
  // range gives a smaller one.
  EXPECT_DOUBLE_EQ(explorer_config(wheeled_profile()).window.half_extent_m, 12.0);
  EXPECT_DOUBLE_EQ(explorer_config(hexapod_profile()).window.half_extent_m, 12.0);
  ExplorerOptions o;
  sensor::RgbdNoiseModel short_range;
  short_range.max_range_m = 4.0;
  o.noise = short_range;
  EXPECT_DOUBLE_EQ(explorer_config(hexapod_profile(), o).window.half_extent_m, 6.0);
  o.window_half_extent_m = 3.0;
  EXPECT_DOUBLE_EQ(explorer_config(hexapod_profile(), o).window.half_extent_m, 3.0);
}

TEST(ExplorerConfig, TakesTheProfilesLimitsUnlessTheOptionsSetThem) {
  const RobotProfile p = wheeled_profile();
  const explore::ExplorerConfig e = explorer_config(p);
  EXPECT_EQ(e.terrain.resolution, map::kDefaultResolution);
  EXPECT_EQ(e.terrain.g_max, p.g_max_m);
  EXPECT_EQ(e.terrain.robot_radius, p.radius_m);
  EXPECT_EQ(e.surface_filter.sensor_height_m, p.sensor_height_m);
  EXPECT_EQ(e.surface_filter.clearance_m, p.clearance_m);
  EXPECT_EQ(e.follower.max_speed_mps, p.max_speed_mps);
  EXPECT_EQ(e.fusion.conflict_sigmas, map::kDefaultConflictSigmas);
  EXPECT_EQ(e.noise.sigma(7.0), mapping_noise_model(p).sigma(7.0));
  ASSERT_TRUE(e.surface_filter.free_space_below.has_value());  // the lidar's test (d)
  EXPECT_FALSE(explorer_config(hexapod_profile()).surface_filter.free_space_below.has_value());

  ExplorerOptions o;
  o.resolution = 0.1;
  o.g_max = 0.2;
  o.robot_radius = 0.25;
  o.sensor_height_m = 0.9;
  o.clearance_m = 2.0;
  o.fusion_conflict_sigmas = 0.0;
  const explore::ExplorerConfig f = explorer_config(p, o);
  EXPECT_EQ(f.terrain.resolution, 0.1);
  EXPECT_EQ(f.terrain.g_max, 0.2);
  EXPECT_EQ(f.terrain.bridge_max_rise, 2.5 * 0.2);
  EXPECT_EQ(f.terrain.bridge_max_gap_cells, 4);  // 0.45 m of 0.1 m cells
  EXPECT_EQ(f.terrain.robot_radius, 0.25);
  EXPECT_EQ(f.surface_filter.sensor_height_m, 0.9);
  EXPECT_EQ(f.surface_filter.clearance_m, 2.0);
  EXPECT_EQ(f.fusion.conflict_sigmas, 0.0);
}

TEST(ExplorerConfig, EarlyDecisionOnlyWhenAsked) {
  ExplorerOptions o;
  o.strategy = explore::Strategy::kTour;
  EXPECT_EQ(explorer_config(wheeled_profile(), o).early_decision_m, 0.0);
  o.early_decision_m = 1.1;
  EXPECT_EQ(explorer_config(wheeled_profile(), o).early_decision_m, 1.1);
  o.early_decision_m = -1.0;
  EXPECT_THROW(explorer_config(wheeled_profile(), o), std::invalid_argument);
}

TEST(ExplorerConfig, SmoothPathsByDefaultForEveryStrategyButThePapers) {
  ExplorerOptions o;
  EXPECT_EQ(o.strategy, explore::Strategy::kTour);  // the missions' default
  EXPECT_EQ(explorer_config(wheeled_profile(), o).corner_cut_m, 0.5);
  o.strategy = explore::Strategy::kPaper;
  EXPECT_EQ(explorer_config(wheeled_profile(), o).corner_cut_m, 0.0);
  o.strategy = explore::Strategy::kNearest;
  EXPECT_EQ(explorer_config(wheeled_profile(), o).corner_cut_m, 0.5);
  o.smooth_paths = false;
  EXPECT_EQ(explorer_config(wheeled_profile(), o).corner_cut_m, 0.0);
}

TEST(ExplorerConfig, PursuitOnlyWhenAsked) {
  ExplorerOptions o;
  EXPECT_EQ(explorer_config(wheeled_profile(), o).follower.lookahead_m, 0.0);  // the paper's law
  o.strategy = explore::Strategy::kTour;
  EXPECT_EQ(explorer_config(wheeled_profile(), o).follower.lookahead_m, 0.0);
  o.follower_lookahead_m = 0.6;
  EXPECT_DOUBLE_EQ(explorer_config(wheeled_profile(), o).follower.lookahead_m, 0.6);
  o.follower_lookahead_m = -1.0;
  EXPECT_THROW(explorer_config(wheeled_profile(), o), std::invalid_argument);
}

// The blind disc: the camera pitched 20 degrees with half of a 58 degree field below its axis
// meets the floor 0.25 m below at 0.25 / tan(49 deg) ahead of the lens, 0.15 m ahead of the
// centre; a level lidar's lowest beam (15 degrees down) 0.6 / tan(15 deg) away.
TEST(ExplorerConfig, BlindRadiusIsWhereTheLowestRayMeetsTheFloor) {
  constexpr double kDeg = std::numbers::pi / 180.0;
  EXPECT_NEAR(blind_radius(hexapod_profile()), 0.25 / std::tan(49.0 * kDeg) + 0.15, 1e-12);
  EXPECT_NEAR(blind_radius(wheeled_profile()), 0.6 / std::tan(15.0 * kDeg), 1e-12);
  EXPECT_NEAR(explorer_config(wheeled_profile()).tour.min_range_m,
              blind_radius(wheeled_profile()) + 0.5, 1e-12);
}

TEST(ExplorerConfig, OptionsOutOfRangeAreErrors) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (const double bad : {0.0, -1.0, nan}) {
    ExplorerOptions o;
    o.resolution = bad;
    EXPECT_THROW(explorer_config(wheeled_profile(), o), std::invalid_argument) << bad;
    o = ExplorerOptions{};
    o.window_half_extent_m = bad;
    EXPECT_THROW(explorer_config(wheeled_profile(), o), std::invalid_argument) << bad;
  }
  ExplorerOptions o;
  o.strategy = explore::Strategy::kTour;
  o.global_memory = false;  // the tour needs the memory
  EXPECT_THROW(explorer_config(wheeled_profile(), o), std::invalid_argument);
  RobotProfile camera = hexapod_profile();
  camera.mapping_heading_sigma_rad = 0.01;  // for a lidar only
  EXPECT_THROW(explorer_config(camera), std::invalid_argument);
}

TEST(ExplorerConfig, MapperConfigIsTheExplorersMappingHalf) {
  const explore::ExplorerConfig e = explorer_config(hexapod_profile());
  const mapping::MapperConfig m =
      mapper_config(hexapod_profile(), {}, map::StorageKind::kCachedQuadtree);
  EXPECT_EQ(m.storage, map::StorageKind::kCachedQuadtree);
  EXPECT_EQ(m.resolution_m, e.terrain.resolution);
  EXPECT_EQ(m.window.half_extent_m, e.window.half_extent_m);
  EXPECT_EQ(m.surface_filter.clearance_m, e.surface_filter.clearance_m);
  EXPECT_EQ(m.fusion.conflict_sigmas, e.fusion.conflict_sigmas);
}

}  // namespace
}  // namespace burrow::robot
