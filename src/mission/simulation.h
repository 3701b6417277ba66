#pragma once

// The simulated side of a mission: the world, its ground truth, the robot's motion on it, the
// drifting localization and the sensor, plus the explorer configuration burrow runs with. A
// mission and a soak build the same simulation and differ only in who steers.

#include <cstdint>
#include <optional>

#include "burrow/control/pose2.h"
#include "burrow/explore/config.h"
#include "burrow/mission/mission.h"
#include "burrow/robot/robot_profile.h"
#include "burrow/sim/coverage_bound.h"
#include "burrow/sim/ground_truth.h"
#include "burrow/sim/localization.h"
#include "burrow/sim/robot_motion.h"
#include "burrow/sim/sim_sensors.h"
#include "burrow/sim/world.h"

namespace burrow::mission {

/// The robot's motion asks the ground truth what the floor is like.
class GroundTruthOracle final : public sim::TerrainOracle {
 public:
  explicit GroundTruthOracle(const sim::GroundTruth& gt) : gt_(&gt) {}
  map::MapGeometry geometry() const override { return gt_->geometry(); }
  std::optional<float> floor_height(map::CellIndex c) const override {
    return gt_->floor_height(c);
  }
  bool is_traversable(map::CellIndex c) const override { return gt_->is_traversable(c); }

 private:
  const sim::GroundTruth* gt_;
};

/// The robot's profile with the config's sensor when it sets one, and its drift scaled by the
/// config's drift_scale.
robot::RobotProfile mission_profile(const MissionConfig& config);

/// The seed of the mission's localization drift: the config's drift seed, else its seed.
std::uint64_t localization_seed(const MissionConfig& config);

class Simulation {
 public:
  /// Builds the world and its ground truth for `config` (already validated) and puts the robot
  /// at `place` (default: config.start, else the world's start). Throws std::invalid_argument for
  /// an unknown world or robot, a world file that cannot be read, or a start that is not on
  /// traversable floor. Not movable: the motion keeps a pointer into the ground truth.
  explicit Simulation(const MissionConfig& config, std::optional<control::Pose2> place = {});
  Simulation(const Simulation&) = delete;
  Simulation& operator=(const Simulation&) = delete;

  const MissionConfig& config() const { return config_; }
  const robot::RobotProfile& profile() const { return profile_; }
  const sim::World& world() const { return world_; }
  const sim::GroundTruth& truth() const { return truth_; }
  const sim::Scanner& scanner() const { return scanner_; }
  const explore::ExplorerConfig& explorer_config() const { return explorer_; }
  sim::RobotMotion& motion() { return motion_; }
  const sim::RobotMotion& motion() const { return motion_; }
  sim::DriftingLocalization& localization() { return localization_; }
  const sim::DriftingLocalization& localization() const { return localization_; }

 private:
  MissionConfig config_;
  robot::RobotProfile profile_;
  sim::World world_;
  sim::GroundTruth truth_;
  GroundTruthOracle oracle_;
  control::Pose2 place_;  ///< where the robot started
  sim::RobotMotion motion_;
  sim::DriftingLocalization localization_;
  sim::Scanner scanner_;
  explore::ExplorerConfig explorer_;
};

/// How far from the robot's centre its sensor sees the floor at most: the maximum range plus the
/// mount's offset ahead of the centre.
double sensor_reach_m(const robot::RobotProfile& profile);

/// The lower bound on the distance the robot drives before its sensor has seen `coverage` of the
/// reachable ground (sim::coverage_distance_bound) in this simulation's world, from its start,
/// with the robot's sensor_reach_m. Throws std::invalid_argument for a coverage outside (0, 1].
sim::CoverageBound distance_bound(const Simulation& simulation, double coverage = 0.99);

}  // namespace burrow::mission
