// `burrow bound --world W --robot R`: the lower bound on the distance to a coverage of the
// reachable ground, from the world's ground truth (mission::distance_bound).
#include <chrono>
#include <cstdio>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "burrow/mission/mission.h"
#include "burrow/mission/simulation.h"
#include "commands.h"

namespace burrow::cli {
namespace {

struct BoundOptions {
  mission::MissionConfig config;
  std::string up = "auto";
  double coverage = 0.99;
  bool json = false;
};

void run_bound(const BoundOptions& o) {
  mission::MissionConfig c = o.config;
  c.up = mesh_up_axis(o.up);
  mission::validate(c);
  const auto t0 = std::chrono::steady_clock::now();
  const mission::Simulation simulation(c);
  const sim::CoverageBound bound = mission::distance_bound(simulation, o.coverage);
  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  nlohmann::json j;
  j["world"] = simulation.world().name();
  j["robot"] = simulation.profile().name;
  j["seed"] = c.seed;
  j["coverage"] = o.coverage;
  j["reachable_area_m2"] = simulation.truth().reachable_area_m2();
  j["sensor_reach_m"] = mission::sensor_reach_m(simulation.profile());
  j["distance_bound_m"] = bound.distance_m;
  j["witnesses"] = bound.witnesses.size();
  j["wall_time_s"] = wall_s;
  if (o.json) {
    std::cout << j.dump(2) << std::endl;
    return;
  }
  std::printf(
      "bound: %s, %s: no walk from the start sees %.3g of the %.0f m2 of reachable ground in "
      "less than %.1f m (sensor reach %.1f m, %zu witness sets, %.1f s)\n",
      j["world"].get<std::string>().c_str(), j["robot"].get<std::string>().c_str(), o.coverage,
      simulation.truth().reachable_area_m2(), bound.distance_m, j["sensor_reach_m"].get<double>(),
      bound.witnesses.size(), wall_s);
}

}  // namespace

void add_bound_command(CLI::App& app) {
  auto o = std::make_shared<BoundOptions>();
  const std::string worlds = builtin_worlds_text();
  auto* cmd = app.add_subcommand(
      "bound",
      "A lower bound on the distance any exploration drives before its sensor has seen a share "
      "of the reachable ground (from the world's ground truth; docs/exploration-strategies.md)");
  cmd->add_option("--world", o->config.world, "Built-in world (" + worlds + ") or a mesh file")
      ->capture_default_str();
  cmd->add_option("--robot", o->config.robot, "hexapod or wheeled")
      ->capture_default_str()
      ->check(CLI::IsMember({"hexapod", "wheeled"}));
  cmd->add_option("--seed", o->config.seed, "Seed of a built-in world")
      ->capture_default_str()
      ->check(unsigned_integer());
  cmd->add_option("--up", o->up, "Up axis of a mesh file: auto, +x, -x, +y, -y, +z, -z")
      ->capture_default_str();
  cmd->add_option("--coverage", o->coverage, "The share of the reachable ground to be seen")
      ->capture_default_str()
      ->check(finite_number() & CLI::Range(0.01, 1.0));
  cmd->add_flag("--json", o->json, "Print the result as JSON");
  cmd->callback([o] { run_bound(*o); });
}

}  // namespace burrow::cli
