// The node's parameters give a mission's explorer configuration (same names, same defaults).
#include <gtest/gtest.h>

#include <limits>
#include <stdexcept>

#include "burrow/map/geometry.h"
#include "burrow/mission/mission.h"
#include "burrow/robot/robot_profile.h"
#include "burrow/ros/offline_map.h"

namespace burrow::ros {
namespace {

TEST(NodeParams, DefaultsAreTheMissionDefaults) {
  const NodeParams p;
  const mission::MissionConfig m;
  EXPECT_EQ(p.resolution, map::kDefaultResolution);
  EXPECT_EQ(p.robot, m.robot);
  EXPECT_EQ(storage_kind(p), m.storage);
  EXPECT_DOUBLE_EQ(1.0 / p.control_rate_hz, m.options.control_period_s);
  const explore::ExplorerConfig a = explorer_config(p);
  const explore::ExplorerConfig b = mission::explorer_config(m, robot::robot_profile(m.robot));
  EXPECT_EQ(a.terrain.resolution, b.terrain.resolution);
  EXPECT_EQ(a.terrain.g_max, b.terrain.g_max);
  EXPECT_EQ(a.terrain.robot_radius, b.terrain.robot_radius);
  EXPECT_EQ(a.window.half_extent_m, b.window.half_extent_m);
  EXPECT_EQ(a.surface_filter.sensor_height_m, b.surface_filter.sensor_height_m);
  EXPECT_EQ(a.surface_filter.clearance_m, b.surface_filter.clearance_m);
  EXPECT_EQ(a.follower.max_speed_mps, b.follower.max_speed_mps);
  EXPECT_EQ(a.start_search_radius_m, b.start_search_radius_m);
  EXPECT_EQ(a.memory.enabled, b.memory.enabled);
  EXPECT_EQ(a.fusion.conflict_sigmas, b.fusion.conflict_sigmas);
  EXPECT_EQ(a.fusion.conflict_sigmas, 3.0);
}

TEST(NodeParams, OverridesApply) {
  NodeParams p;
  p.robot = "hexapod";
  p.gmax = 0.3;
  p.robot_radius = 0.7;
  p.window = 5.0;
  p.resolution = 0.1;
  p.local_only = true;
  p.strategy = "paper";  // the others need the global memory
  p.fusion_conflict_sigmas = 0.0;
  const explore::ExplorerConfig e = explorer_config(p);
  EXPECT_EQ(e.fusion.conflict_sigmas, 0.0);
  EXPECT_EQ(e.terrain.g_max, 0.3);
  EXPECT_EQ(e.terrain.robot_radius, 0.7);
  EXPECT_EQ(e.window.half_extent_m, 5.0);
  EXPECT_EQ(e.terrain.resolution, 0.1);
  EXPECT_FALSE(e.memory.enabled);
  EXPECT_EQ(e.surface_filter.sensor_height_m, robot::robot_profile("hexapod").sensor_height_m);
}

TEST(NodeParams, StrategyIsTheMissionsChoice) {
  NodeParams p;
  EXPECT_EQ(explorer_config(p).strategy, explore::Strategy::kTour);  // the CLI's default
  p.strategy = "nearest";
  EXPECT_EQ(explorer_config(p).strategy, explore::Strategy::kNearest);
  // Not set, ~strategy is the CLI's choice: the paper's rule when the memory is off.
  EXPECT_EQ(default_strategy(false), "tour");
  EXPECT_EQ(default_strategy(true), "paper");
  p.local_only = true;
  p.strategy = default_strategy(p.local_only);
  EXPECT_NO_THROW(validate(p));
  EXPECT_EQ(explorer_config(p).strategy, explore::Strategy::kPaper);
}

TEST(NodeParams, BadValuesNameTheParameter) {
  auto says = [](NodeParams p, const std::string& what) {
    try {
      validate(p);
      ADD_FAILURE() << "accepted, expected: " << what;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
  };
  NodeParams p;
  p.mode = "flying";
  says(p, "~mode");
  p = {};
  p.strategy = "greedy";
  says(p, "~strategy");
  p = {};
  p.strategy = "tour";
  p.local_only = true;
  says(p, "~local_only");
  p = {};
  p.resolution = 0.0;
  says(p, "~resolution");
  p = {};
  p.storage = "octree";
  says(p, "unknown storage 'octree'");
  p = {};
  p.robot = "drone";
  says(p, "drone");
  p = {};
  p.tf_timeout_s = -1.0;
  says(p, "~tf_timeout");
  p = {};
  p.queue_size = 0;
  says(p, "~queue_size");
  p = {};
  p.overflow = "block";
  says(p, "~overflow");
  p = {};
  p.keep_every = 0;
  says(p, "~keep_every");
  p = {};
  p.diagnostic_period_s = 0.0;
  says(p, "~diagnostic_period");
  p = {};
  p.fusion_conflict_sigmas = -1.0;
  says(p, "~fusion_conflict_sigmas");
  p = {};
  p.autosave_period_s = -1.0;
  says(p, "~autosave_period");
  p = {};
  p.autosave_period_s = std::numeric_limits<double>::infinity();
  says(p, "~autosave_period");
  p = {};
  p.save_path = "";
  says(p, "~save_path");
}

}  // namespace
}  // namespace burrow::ros
