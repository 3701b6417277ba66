// burrow_sim_node: the built-in simulator behind ROS, so that burrow_node's exploration mode can
// be tried (and tested) against a simulated robot as against Gazebo before the real one
// (docs/ros.md, "The simulator node"). It runs a mission's loop (mission/mission_loop.h) with
// the explorer's decisions replaced by the node's: every control period it publishes the
// estimated pose on /tf and the sim time on /clock, every scan the cloud on /points; it waits
// for the node to map each cloud (~mapped) and for its command on cmd_vel, so the two run in
// lockstep whatever the machine's speed. A shadow map built here from the same clouds (the
// node's map, cloud for cloud: NodeIntegration.ReplayedBagGivesTheOfflineMap) gives the
// coverage against the ground truth. It ends when the node reports the mission finished
// (~state), at the time limit, or stuck, and writes report.json to ~out.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "burrow/explore/explorer.h"
#include "burrow/map/tiled_tree.h"
#include "burrow/mission/mission.h"
#include "burrow/mission/mission_loop.h"
#include "burrow/mission/simulation.h"
#include "burrow/ros/bridge/sim_bridge.h"
#include "burrow/sim/robot_motion.h"

namespace {

using burrow::ros::SimNodeParams;

int run(const SimNodeParams& p) {
  burrow::mission::MissionConfig config;
  config.world = p.world;
  config.robot = p.robot;
  config.seed = p.seed;
  config.max_sim_time_s = p.max_sim_time_s;
  config.perfect_localization = p.perfect_localization;
  burrow::mission::validate(config);
  burrow::mission::Simulation sim(config);
  using Shadow = burrow::explore::Explorer;
  Shadow shadow(sim.explorer_config());
  burrow::mission::MissionLoop<Shadow> loop(sim, shadow);
  burrow::ros::SimRosBridge ros(p);
  const auto period_ns =
      static_cast<std::int64_t>(std::llround(config.options.control_period_s * 1e9));
  std::int64_t tick = 0;
  std::int64_t command_misses = 0;  // ticks without a new command: the last one held
  ros.publish_clock(tick, period_ns);
  ros.publish_pose(0.0, loop.estimate());
  ros.publish_mount(burrow::sim::sensor_mount(sim.profile()));
  if (!ros.wait_for_node(p.wait_timeout_s)) {
    std::fprintf(stderr,
                 "burrow_sim_node: no node subscribed to /points, /tf and publishing %s/mapped, "
                 "cmd_vel within %.0f s\n",
                 p.node.c_str(), p.wait_timeout_s);
    return 2;
  }
  std::string termination = "time_limit";
  std::string node_state;
  const auto& motion = sim.motion();
  while (loop.t() < config.max_sim_time_s && ros.ok()) {
    ros.publish_pose(loop.t(), loop.estimate());
    bool scanned = false;
    loop.scan_if_due([&](const burrow::mission::ScanRecord& scan) {
      ros.publish_cloud(scan.t, *scan.cloud);
      scanned = true;
    });
    if (scanned && !ros.wait_mapped(loop.t(), p.wait_timeout_s)) {
      std::fprintf(stderr,
                   "burrow_sim_node: %s did not map the cloud at %.3f s within %.0f s (the last "
                   "it mapped: %.3f s)\n",
                   p.node.c_str(), loop.t(), p.wait_timeout_s, ros.last_mapped_s());
      termination = "node_timeout";
      break;
    }
    loop.sample_if_due();
    node_state = ros.node_state();
    if (node_state.rfind("finished", 0) == 0) {
      termination = node_state.substr(node_state.find(':') + 2);
      break;
    }
    ros.publish_clock(tick, period_ns);
    // The node's control timer has the control period: one command per tick. A tick it misses
    // (its timer and the clock a nanosecond apart) keeps the last command.
    auto cmd = ros.wait_command(0.5);
    if (!cmd) {
      ++command_misses;
      cmd = ros.last_command();
    }
    loop.move({cmd->linear, cmd->angular});
    loop.end_tick();
    ++tick;
    if (motion.blocked_time_s() > config.stuck_after_s) {
      termination = "stuck";
      break;
    }
  }
  loop.sample();
  const nlohmann::json report = {{"world", p.world},
                                 {"robot", p.robot},
                                 {"seed", p.seed},
                                 {"termination", termination},
                                 {"node_state", node_state},
                                 {"sim_time_s", loop.t()},
                                 {"scans", loop.scans()},
                                 {"distance_m", loop.distance_m()},
                                 {"coverage", loop.coverage()},
                                 {"observed_coverage", loop.observed_coverage()},
                                 {"known_cells", shadow.map().known_cells()},
                                 {"command_misses", command_misses}};
  std::filesystem::create_directories(p.out);
  std::ofstream(std::filesystem::path(p.out) / "report.json") << report.dump(2) << "\n";
  std::printf("burrow_sim_node: %s, %s: %s after %.1f s sim, coverage %.4f, %.1f m -> %s\n",
              p.world.c_str(), p.robot.c_str(), termination.c_str(), loop.t(), loop.coverage(),
              loop.distance_m(), (std::filesystem::path(p.out) / "report.json").c_str());
  return termination == "node_timeout" ? 1 : 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(burrow::ros::init_sim_node(argc, argv));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "burrow_sim_node: %s\n", e.what());
    return 2;
  }
}
