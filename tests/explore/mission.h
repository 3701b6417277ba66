#pragma once

// A whole exploration mission in a GridWorld with a trivial robot: either an ideal one that
// moves along the follower's waypoints at constant speed (hitting them exactly), or a unicycle
// that integrates the follower's velocity commands.

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <vector>

#include "burrow/explore/explorer.h"
#include "test_world.h"

namespace burrow::explore::testing {

struct MissionOptions {
  double speed_mps = 0.5;  // the ideal robot's speed
  double dt_s = 0.1;
  int ticks_per_cloud = 2;
  double max_time_s = 900.0;
  double sensor_range_m = 3.0;
  double sensor_height_m = 0.3;
  bool unicycle = false;          // integrate the follower's commands instead of moving ideally
  double min_clearance_m = 0.15;  // the robot never comes closer to rock than this
};

struct MissionLog {
  std::vector<Decision> decisions;  // every decision that chose a goal or ended the mission
  std::vector<control::Pose2> trajectory;
  bool finished = false;
  double end_time_s = 0.0;
  double distance_m = 0.0;
  double min_clearance_m = 1e9;
};

inline ExplorerConfig test_config() {
  ExplorerConfig c;
  c.terrain.resolution = 0.1;
  c.terrain.g_max = 0.1;
  c.terrain.robot_radius = 0.2;
  c.terrain.cost_weight = 1.0;
  c.terrain.influence_distance = 0.5;
  c.terrain.cluster_max_size = 20;
  c.terrain.max_expansions = 20000;
  c.window.half_extent_m = 4.0;
  c.follower.max_speed_mps = 0.5;
  c.follower.max_angular_radps = 1.5;
  c.follower.slow_down_distance_m = 0.3;
  c.follower.control_period_s = 0.1;
  return c;
}

inline control::Pose2 integrate_unicycle(const control::Pose2& p, const control::Twist& t,
                                         double dt) {
  control::Pose2 q = p;
  const double dth = t.angular * dt;
  if (std::fabs(t.angular) < 1e-12) {
    q.x += t.linear * dt * std::cos(p.yaw);
    q.y += t.linear * dt * std::sin(p.yaw);
  } else {
    const double r = t.linear / t.angular;
    q.x += r * (std::sin(p.yaw + dth) - std::sin(p.yaw));
    q.y -= r * (std::cos(p.yaw + dth) - std::cos(p.yaw));
  }
  q.yaw = control::wrap_angle(p.yaw + dth);
  return q;
}

// on_decision(explorer, decision) is called right after every decision that chose a goal or
// ended the mission, with the explorer in the state the decision was made in.
template <class OnDecision>
MissionLog run_mission(Explorer& ex, const GridWorld& world, control::Pose2 pose,
                       const MissionOptions& o, OnDecision&& on_decision) {
  MissionLog log;
  const control::PathFollower& follower = ex.core().follower();
  for (int tick = 0;; ++tick) {
    const double t = tick * o.dt_s;
    if (t > o.max_time_s) break;
    if (tick % o.ticks_per_cloud == 0) {
      const Eigen::Vector3d s(pose.x, pose.y, o.sensor_height_m);
      sensor::Pose sensor_pose = sensor::Pose::Identity();
      sensor_pose.translation() = s;
      ex.integrate(world.cloud(s, o.sensor_range_m), sensor_pose, pose, t);
    }
    const Decision d = ex.decide(pose, t);
    if (d.kind != DecisionKind::kKeep && d.kind != DecisionKind::kWaiting) {
      log.decisions.push_back(d);
      on_decision(ex, d);
    }
    if (ex.finished()) {
      log.finished = true;
      log.end_time_s = t;
      break;
    }
    const control::Pose2 before = pose;
    if (o.unicycle) {
      pose = integrate_unicycle(pose, ex.command(pose), o.dt_s);
    } else {
      ex.command(pose);  // takes the waypoints already reached
      double step = o.speed_mps * o.dt_s;
      while (step > 1e-12 && !follower.finished()) {
        const map::Point2 w = follower.path()[follower.current_waypoint()];
        const double dist = std::hypot(w.x - pose.x, w.y - pose.y);
        if (dist > 0.0) pose.yaw = std::atan2(w.y - pose.y, w.x - pose.x);
        if (dist <= step) {
          pose.x = w.x;
          pose.y = w.y;
          step -= dist;
        } else {
          pose.x += step * (w.x - pose.x) / dist;
          pose.y += step * (w.y - pose.y) / dist;
          step = 0.0;
        }
        ex.command(pose);
      }
    }
    log.distance_m += std::hypot(pose.x - before.x, pose.y - before.y);
    log.trajectory.push_back(pose);
    log.min_clearance_m = std::min(log.min_clearance_m, world.clearance({pose.x, pose.y}, 1.0));
  }
  return log;
}

inline MissionLog run_mission(Explorer& ex, const GridWorld& world, control::Pose2 pose,
                              const MissionOptions& o) {
  return run_mission(ex, world, pose, o, [](const Explorer&, const Decision&) {});
}

// A T-shaped tunnel at 0.1 m: a 20 m main corridor along x and a 10.8 m side branch along y
// 3 m from the start, both 1.2 m wide and both dead ends. From the end of either, the other's
// frontier lies far outside the 4 m window.
inline GridWorld t_junction_world() {
  GridWorld w(0.1, CellBox{{-20, -20}, {240, 140}});
  w.add_floor(0.0, 0.0, 20.0, 1.2);
  w.add_floor(3.0, 1.2, 4.2, 12.0);
  return w;
}
inline control::Pose2 t_junction_start() {
  return {1.0, 0.6, 0.0};
}

// Copy of any storage's content into a DenseGrid, for the brute-force references.
template <class Storage>
map::DenseGrid to_grid(const Storage& s) {
  map::DenseGrid g(s.geometry());
  s.for_each_known([&](map::CellIndex c, const map::Cell& v) { g.set(c, v); });
  return g;
}

}  // namespace burrow::explore::testing
