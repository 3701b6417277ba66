#include "burrow/mission/simulation.h"

#include <cmath>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <variant>

#include "burrow/sim/builtin_worlds.h"
#include "burrow/sim/mesh_loader.h"

namespace burrow::mission {
namespace {

sim::World make_world(const MissionConfig& c) {
  if (sim::is_builtin_world(c.world)) return sim::make_builtin_world(c.world, c.seed);
  if (!std::filesystem::exists(c.world)) {
    std::string names;
    for (const auto& n : sim::builtin_world_names()) names += (names.empty() ? "" : ", ") + n;
    throw std::invalid_argument("world '" + c.world + "' is neither a built-in world (" + names +
                                ") nor a file");
  }
  sim::MeshLoadOptions options;
  options.up = c.up;
  try {
    return sim::load_world_file(c.world, options, c.start);
  } catch (const std::runtime_error& e) {
    // A mesh that cannot be read is the user's file, not a fault of the mission: exit code 2.
    throw std::invalid_argument(e.what());
  }
}

sim::GroundTruth make_truth(const MissionConfig& c, const robot::RobotProfile& profile,
                            const sim::World& world) {
  sim::GroundTruthConfig gtc;
  gtc.resolution = c.options.resolution;
  gtc.g_max = c.options.g_max.value_or(profile.g_max_m);
  gtc.robot_radius = c.options.robot_radius.value_or(profile.radius_m);
  gtc.max_step = profile.max_step_m;
  gtc.min_headroom = profile.clearance_m;  // the same ceiling rule as the map's filter
  gtc.start = c.start;
  sim::GroundTruth truth = sim::compute_ground_truth(world, gtc);
  if (!truth.start_found() || truth.reachable_cells() == 0) {
    throw std::invalid_argument("world '" + world.name() +
                                "': the start pose is not on traversable floor for this robot");
  }
  return truth;
}

control::Pose2 start_place(const MissionConfig& c, const sim::World& world) {
  const sim::StartPose start = c.start.value_or(world.start());
  return {start.x, start.y, start.yaw};
}

}  // namespace

robot::RobotProfile mission_profile(const MissionConfig& config) {
  robot::RobotProfile p = robot::robot_profile(config.robot);
  if (config.sensor) p.sensor = *config.sensor;
  // What the tracker does, not what the mapping assumes of it: mapping_heading_sigma_rad stays.
  robot::LocalizationDrift& d = p.drift;
  d.position_per_m *= config.drift_scale;
  d.yaw_per_rad *= config.drift_scale;
  d.yaw_per_m *= config.drift_scale;
  d.height_per_m *= config.drift_scale;
  d.yaw_scale_sd *= config.drift_scale;
  return p;
}

std::uint64_t localization_seed(const MissionConfig& config) {
  return drift_seed_of(config) ^ 0x10ca112a7e0ULL;
}

Simulation::Simulation(const MissionConfig& config, std::optional<control::Pose2> place)
    : config_(config),
      profile_(mission_profile(config_)),
      world_(make_world(config_)),
      truth_(make_truth(config_, profile_, world_)),
      oracle_(truth_),
      place_(place.value_or(start_place(config_, world_))),
      motion_(profile_, oracle_, place_.x, place_.y, place_.yaw),
      localization_(profile_.drift, localization_seed(config_), config_.perfect_localization),
      scanner_(profile_.sensor),
      explorer_(mission::explorer_config(config_, profile_)) {}

double sensor_reach_m(const robot::RobotProfile& profile) {
  const double range = std::visit([](const auto& s) { return s.max_range_m; }, profile.sensor);
  return range + std::abs(profile.sensor_forward_m);
}

sim::CoverageBound distance_bound(const Simulation& simulation, double coverage) {
  sim::CoverageBoundConfig config;
  config.sensor_reach_m = sensor_reach_m(simulation.profile());
  config.coverage = coverage;
  return sim::coverage_distance_bound(sim::coverage_raster(simulation.truth()), config);
}

}  // namespace burrow::mission
