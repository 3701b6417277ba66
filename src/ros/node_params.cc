#include "burrow/ros/node_params.h"

#include <cmath>
#include <stdexcept>

#include "burrow/map/geometry.h"
#include "burrow/map/storage_kind.h"
#include "burrow/robot/explorer_config.h"
#include "burrow/robot/robot_profile.h"
#include "burrow/ros/cloud_queue.h"
#include "burrow/ros/offline_map.h"

namespace burrow::ros {

namespace {

[[noreturn]] void bad(const std::string& name, const std::string& what) {
  throw std::invalid_argument("parameter ~" + name + ": " + what);
}

}  // namespace

void validate(const NodeParams& p) {
  if (p.cloud_topic.empty()) bad("cloud_topic", "must not be empty");
  if (p.map_frame.empty()) bad("map_frame", "must not be empty");
  if (!(p.tf_timeout_s >= 0.0 && std::isfinite(p.tf_timeout_s))) bad("tf_timeout", "must be >= 0");
  if (p.queue_size < 1) bad("queue_size", "must be >= 1");
  if (!parse_overflow_policy(p.overflow)) {
    bad("overflow", "must be drop_oldest or keep_every, got '" + p.overflow + "'");
  }
  if (p.keep_every < 1) bad("keep_every", "must be >= 1");
  if (!(p.diagnostic_period_s > 0.0 && std::isfinite(p.diagnostic_period_s))) {
    bad("diagnostic_period", "must be > 0");
  }
  if (p.mode != "mapping" && p.mode != "exploration") {
    bad("mode", "must be mapping or exploration, got '" + p.mode + "'");
  }
  if (!explore::parse_strategy(p.strategy)) {
    bad("strategy", "must be paper, nearest or tour, got '" + p.strategy + "'");
  }
  if (p.strategy != "paper" && p.local_only) {
    bad("strategy", "'" + p.strategy + "' needs the global memory (~local_only false)");
  }
  if (!(p.resolution > 0.0 && std::isfinite(p.resolution))) bad("resolution", "must be > 0");
  if (p.gmax && !(*p.gmax > 0.0)) bad("gmax", "must be > 0");
  if (p.robot_radius && !(*p.robot_radius >= 0.0)) bad("robot_radius", "must be >= 0");
  if (p.window && !(*p.window > 0.0 && std::isfinite(*p.window))) bad("window", "must be > 0");
  if (!(p.control_rate_hz >= 2.0 && std::isfinite(p.control_rate_hz))) {
    bad("control_rate", "must be >= 2 Hz (the follower's period is at most 0.5 s)");
  }
  if (p.elevation_every < 1) bad("elevation_every", "must be >= 1");
  if (!(p.autosave_period_s >= 0.0 && std::isfinite(p.autosave_period_s))) {
    bad("autosave_period", "must be >= 0 (0: never)");
  }
  if (p.save_path.empty()) bad("save_path", "must not be empty");
  if (!(p.fusion_conflict_sigmas >= 0.0 && std::isfinite(p.fusion_conflict_sigmas))) {
    bad("fusion_conflict_sigmas", "must be >= 0");
  }
  try {
    (void)storage_kind(p);
    (void)robot::robot_profile(p.robot);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("parameter ~storage or ~robot: ") + e.what());
  }
}

std::string default_strategy(bool local_only) {
  return std::string(explore::strategy_name(robot::default_strategy(!local_only)));
}

map::StorageKind storage_kind(const NodeParams& p) {
  return map::parse_storage_kind(p.storage);
}

explore::ExplorerConfig explorer_config(const NodeParams& p) {
  robot::ExplorerOptions o;
  o.resolution = p.resolution;
  o.g_max = p.gmax;
  o.robot_radius = p.robot_radius;
  o.window_half_extent_m = p.window;
  o.global_memory = !p.local_only;
  o.strategy = explore::parse_strategy(p.strategy).value();  // validate() checked it
  o.fusion_conflict_sigmas = p.fusion_conflict_sigmas;
  o.control_period_s = 1.0 / p.control_rate_hz;
  return robot::explorer_config(robot::robot_profile(p.robot), o);
}

}  // namespace burrow::ros
