// `burrow soak`: a long simulated run on a scripted tour, recording memory and per-scan latency
// over time, and its verdict (see src/mission/soak.h and docs/reliability.md).
#include <cmath>
#include <cstdio>
#include <memory>
#include <stdexcept>
#include <string>

#include "burrow/mission/soak.h"
#include "burrow/sim/builtin_worlds.h"
#include "commands.h"
#include "progress.h"

namespace burrow::cli {
namespace {

struct SoakOptions {
  mission::SoakConfig config;
  std::string storage = "tiled";
  double distance_km = 10.0;
  double max_sim_time_s = 0.0;  // 0: the soak's default
  std::string out = "out/soak";
};

void run_soak(SoakOptions& o) {
  auto& c = o.config;
  c.mission.storage = map::parse_storage_kind(o.storage);
  c.distance_m = 1000.0 * o.distance_km;
  if (o.max_sim_time_s > 0.0) c.max_sim_time_s = o.max_sim_time_s;
  mission::SoakResult result;
  {
    ProgressPrinter printer("soak");
    result = mission::run_soak(c, o.out, [&](const mission::SoakProgress& p) {
      char line[256];
      std::snprintf(line, sizeof line,
                    "distance %8.1f / %.0f m  sim %8.1f s  legs %3lld  cells %zu  RSS %.1f MiB",
                    p.distance_m, p.target_distance_m, p.sim_time_s, static_cast<long long>(p.legs),
                    p.known_cells, static_cast<double>(p.resident_bytes) / (1024.0 * 1024.0));
      printer(p.distance_m / p.target_distance_m, line);
    });
  }
  const auto& cfg = result.report["config"];
  const auto& t = result.report["totals"];
  std::printf(
      "soak: %s, %s, %s: %s after %.0f s sim (%.1f s wall), %.1f m in %lld legs, %s known cells, "
      "map %.1f MB, checksum %s -> %s/soak.json\n",
      cfg["world"].get<std::string>().c_str(), cfg["robot"].get<std::string>().c_str(),
      cfg["storage"].get<std::string>().c_str(), t["termination"].get<std::string>().c_str(),
      t["sim_time_s"].get<double>(), t["wall_time_s"].get<double>(), t["distance_m"].get<double>(),
      static_cast<long long>(t["legs"].get<std::int64_t>()),
      std::to_string(t["map"]["known_cells"].get<std::size_t>()).c_str(),
      static_cast<double>(t["map"]["memory_bytes"].get<std::size_t>()) / 1e6,
      t["map"]["checksum"].get<std::string>().c_str(), o.out.c_str());
  // The run at the start and at the end of every tenth of the distance (see tenths_fields);
  // the latency is that of the tenth's scans.
  const auto& rep = result.report;
  auto at = [&](const nlohmann::json& row, const char* fields, const char* name) {
    const auto& f = rep[fields];
    for (std::size_t k = 0; k < f.size(); ++k) {
      if (f[k] == name) return row[k];
    }
    throw std::logic_error(std::string("soak.json has no field ") + name);
  };
  constexpr double kMiB = 1024.0 * 1024.0;
  std::printf("soak: %10s %9s %12s %8s %8s %8s %9s %9s %8s\n", "distance_m", "sim_s", "known_cells",
              "map_MB", "B/cell", "RSS_MiB", "p99_ms", "cpu_p99", "nodes");
  const auto& first = rep["series"].front();
  std::printf("soak: %10.1f %9.1f %12zu %8.2f %8.2f %8.1f %9s %9s %8zu\n",
              at(first, "series_fields", "distance_m").get<double>(),
              at(first, "series_fields", "sim_time_s").get<double>(),
              at(first, "series_fields", "known_cells").get<std::size_t>(),
              at(first, "series_fields", "map_bytes").get<double>() / 1e6,
              at(first, "series_fields", "bytes_per_known_cell").get<double>(),
              at(first, "series_fields", "resident_bytes").get<double>() / kMiB, "-", "-",
              at(first, "series_fields", "route_nodes").get<std::size_t>());
  for (const auto& b : rep["tenths"]) {
    const auto known = at(b, "tenths_fields", "known_cells").get<std::size_t>();
    const auto bytes = at(b, "tenths_fields", "map_bytes").get<double>();
    std::printf("soak: %10.1f %9.1f %12zu %8.2f %8.2f %8.1f %9.1f %9.1f %8zu\n",
                at(b, "tenths_fields", "to_m").get<double>(),
                at(b, "tenths_fields", "to_s").get<double>(), known, bytes / 1e6,
                known ? bytes / static_cast<double>(known) : 0.0,
                at(b, "tenths_fields", "resident_bytes").get<double>() / kMiB,
                at(b, "tenths_fields", "step_ms_p99").get<double>(),
                at(b, "tenths_fields", "cpu_ms_p99").get<double>(),
                at(b, "tenths_fields", "route_nodes").get<std::size_t>());
  }
  // Where each tenth's scan time went (mean wall ms; planning per decision, the rest per scan).
  std::printf("soak: %6s %8s %8s %8s %8s %8s %8s %8s %10s\n", "tenth", "scan", "window", "insert",
              "terrain", "memory", "other", "planning", "plan_p99");
  for (const auto& tenth : rep["tenth_steps"]) {
    const auto& st = tenth["steps"];
    auto mean = [&](const char* name) { return st[name]["mean_ms"].get<double>(); };
    const double terrain = mean("traversability") + mean("growing") + mean("cost_map") +
                           mean("frontiers") + mean("clustering");
    std::printf("soak: %6d %8.2f %8.2f %8.2f %8.2f %8.2f %8.2f %8.1f %10.1f\n",
                tenth["tenth"].get<int>(), tenth["scan_mean_ms"].get<double>(),
                mean("window_update"), mean("insert"), terrain, mean("memory"),
                tenth["other_ms_per_scan"].get<double>(), mean("planning"),
                st["planning"]["p99_ms"].get<double>());
  }
  for (const std::string& line : result.verdict) std::printf("soak: %s\n", line.c_str());
}

}  // namespace

void add_soak_command(CLI::App& app) {
  auto o = std::make_shared<SoakOptions>();
  o->config.mission.world = "network";
  const std::string worlds = builtin_worlds_text();
  auto* cmd = app.add_subcommand(
      "soak", "Long run on a scripted tour: memory and per-scan latency over time, and a verdict");
  cmd->add_option("--world", o->config.mission.world,
                  "Built-in world (" + worlds + ") or a mesh file")
      ->capture_default_str();
  cmd->add_option("--robot", o->config.mission.robot, "hexapod or wheeled")
      ->capture_default_str()
      ->check(CLI::IsMember({"hexapod", "wheeled"}));
  cmd->add_option("--storage", o->storage,
                  "grid, quadtree, cached_quadtree, tiled, tiled_quantised")
      ->capture_default_str();
  cmd->add_option("--seed", o->config.mission.seed, "World, sensor noise, drift and tour seed")
      ->capture_default_str()
      ->check(unsigned_integer());
  cmd->add_option("--distance-km", o->distance_km, "Distance to drive, km")
      ->capture_default_str()
      ->check(finite_number() & CLI::Range(0.001, 1000.0));
  cmd->add_option("--max-sim-time", o->max_sim_time_s,
                  "Sim time limit, s (default: five times the distance at the robot's top speed)")
      ->check(finite_number() & CLI::Range(1.0, 1e8));
  cmd->add_flag("--perfect-localization", o->config.mission.perfect_localization,
                "The mapping sees the true pose (no drift)");
  add_drift_options(cmd, o->config.mission.drift_seed, o->config.mission.drift_scale);
  cmd->add_option("--out", o->out, "Output folder (soak.json, soak.csv)")->capture_default_str();
  cmd->callback([o] { run_soak(*o); });
}

}  // namespace burrow::cli
