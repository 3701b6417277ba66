#include "terrain_benchmark.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <sstream>

#include "burrow/map/checksum.h"
#include "burrow/map/elevation_map.h"
#include "burrow/map/storage_kind.h"
#include "burrow/terrain/pipeline.h"
#include "scene_workload.h"

namespace burrow::bench {
namespace {

using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

std::uint64_t digest_layers(const terrain::TerrainPipeline& p) {
  const auto& l = p.layers();
  std::uint64_t h = map::mix64(static_cast<std::uint64_t>(l.cells()));
  for (std::size_t k = 0; k < l.cells(); ++k) {
    h = map::mix64(h ^ (std::uint64_t{l.traversable[k]} | std::uint64_t{l.grown[k]} << 8 |
                        std::uint64_t{l.frontier[k]} << 16 |
                        std::uint64_t{std::bit_cast<std::uint32_t>(l.distance[k])} << 24));
  }
  for (const auto& c : p.clusters()) {
    h = map::mix64(
        h ^ (static_cast<std::uint64_t>(static_cast<std::uint32_t>(c.representative.i)) << 32 |
             static_cast<std::uint32_t>(c.representative.j)));
  }
  return h;
}

template <map::ElevationStorage S>
TerrainBenchRow measure(const std::string& name, S& s, const std::vector<map::CellIndex>& path,
                        const TerrainBenchConfig& cfg, double half_m) {
  TerrainBenchRow row;
  row.storage = name;
  row.window_side_m = 2.0 * half_m;
  terrain::TerrainPipeline pipeline(cfg.terrain);
  TerrainStepMeans sum;
  for (const auto& c : path) {
    const auto t0 = Clock::now();
    s.update_window(c);
    sum.cache_update += ms_since(t0);
    const auto view = s.view(s.window());
    terrain::StepTimes best = pipeline.run(view);
    for (int r = 1; r < cfg.repeats; ++r) {
      const terrain::StepTimes& t = pipeline.run(view);
      best.traversability_ms = std::min(best.traversability_ms, t.traversability_ms);
      best.growing_ms = std::min(best.growing_ms, t.growing_ms);
      best.cost_map_ms = std::min(best.cost_map_ms, t.cost_map_ms);
      best.frontiers_ms = std::min(best.frontiers_ms, t.frontiers_ms);
      best.clustering_ms = std::min(best.clustering_ms, t.clustering_ms);
    }
    sum.traversability += best.traversability_ms;
    sum.growing += best.growing_ms;
    sum.cost_map += best.cost_map_ms;
    sum.frontiers += best.frontiers_ms + best.clustering_ms;
    const auto a = pipeline.select_goal(c, terrain::GoalMethod::kAStarPerRepresentative);
    sum.goal_astar += pipeline.times().goal_selection_ms;
    const auto d = pipeline.select_goal(c, terrain::GoalMethod::kSingleDijkstra);
    sum.goal_dijkstra += pipeline.times().goal_selection_ms;
    row.goals_agree = row.goals_agree && a.cluster == d.cluster;
    row.window_cells = s.window().cells();
    row.result_digest = map::mix64(row.result_digest ^ digest_layers(pipeline));
    for (const auto& cl : pipeline.clusters()) row.frontier_cells += cl.cells.size();
    row.clusters += pipeline.clusters().size();
  }
  const double n = path.empty() ? 1.0 : static_cast<double>(path.size());
  row.mean = {sum.cache_update / n, sum.traversability / n, sum.growing / n,      sum.cost_map / n,
              sum.frontiers / n,    sum.goal_astar / n,     sum.goal_dijkstra / n};
  return row;
}

}  // namespace

TerrainBenchReport run_terrain_benchmark(const TerrainBenchConfig& config,
                                         const std::function<void(const std::string&)>& progress) {
  std::vector<map::StorageKind> kinds;
  for (const auto& name : config.storages) kinds.push_back(map::parse_storage_kind(name));
  terrain::TerrainConfig tc = config.terrain;
  tc.resolution = config.scene.resolution;
  terrain::validate(tc);
  TerrainBenchConfig cfg = config;
  cfg.terrain = tc;
  auto say = [&](const std::string& s) {
    if (progress) progress(s);
  };
  say("generating the tunnel scene");
  const sim::TunnelScene scene = sim::make_tunnel_scene(config.scene);
  const auto path = positions_along_tunnels(scene, config.spacing_m, config.positions);
  TerrainBenchReport report;
  report.config = cfg;
  report.scene_cells = scene.cells.size();
  for (const map::StorageKind kind : kinds) {
    const std::string name(map::storage_name(kind));
    say("measuring " + name);
    for (const double half : config.window_half_extents_m) {
      map::with_storage(kind, scene.geometry, map::WindowConfig{half}, [&](auto& s) {
        fill_with_scene(s, scene, 20'000, [](auto&& work) {
          work();
          return 0.0;
        });
        report.rows.push_back(measure(name, s, path, cfg, half));
      });
    }
  }
  return report;
}

nlohmann::json to_json(const TerrainBenchReport& report) {
  nlohmann::json rows = nlohmann::json::array();
  for (const auto& r : report.rows) {
    char digest[32];
    std::snprintf(digest, sizeof digest, "%016llx",
                  static_cast<unsigned long long>(r.result_digest));
    rows.push_back({{"storage", r.storage},
                    {"window_side_m", r.window_side_m},
                    {"window_cells", r.window_cells},
                    {"cache_update_ms", r.mean.cache_update},
                    {"traversability_ms", r.mean.traversability},
                    {"growing_ms", r.mean.growing},
                    {"cost_map_ms", r.mean.cost_map},
                    {"frontiers_ms", r.mean.frontiers},
                    {"total_ms", r.mean.total()},
                    {"goal_astar_ms", r.mean.goal_astar},
                    {"goal_dijkstra_ms", r.mean.goal_dijkstra},
                    {"goals_agree", r.goals_agree},
                    {"clusters", r.clusters},
                    {"result_digest", digest}});
  }
  return {{"scene_cells", report.scene_cells},
          {"positions", report.config.positions},
          {"repeats", report.config.repeats},
          {"rows", rows}};
}

std::string to_markdown(const TerrainBenchReport& report) {
  std::ostringstream o;
  char line[640];
  for (const double half : report.config.window_half_extents_m) {
    const TerrainBenchRow* grid = nullptr;
    for (const auto& r : report.rows) {
      if (r.storage == "grid" && r.window_side_m == 2.0 * half) grid = &r;
    }
    bool header = false;
    for (const auto& r : report.rows) {
      if (r.window_side_m != 2.0 * half) continue;
      if (!header) {
        std::snprintf(line, sizeof line,
                      "\nWindow %.0f m x %.0f m (%lld cells), mean ms per scan over %d positions "
                      "(each process the fastest of %d runs); (x) = ratio to the grid\n\n",
                      2.0 * half, 2.0 * half, static_cast<long long>(r.window_cells),
                      report.config.positions, report.config.repeats);
        o << line;
        o << "| storage | cache update | traversability | growing | cost map | frontiers + "
             "clustering | total | goal: A* each | goal: one Dijkstra |\n"
             "|---|---:|---:|---:|---:|---:|---:|---:|---:|\n";
        header = true;
      }
      auto cell = [&](double v, double g) {
        char b[64];
        if (grid && g > 0.0 && &r != grid) {
          std::snprintf(b, sizeof b, "%.3f (%.2fx)", v, v / g);
        } else {
          std::snprintf(b, sizeof b, "%.3f", v);
        }
        return std::string(b);
      };
      const TerrainStepMeans g = grid ? grid->mean : TerrainStepMeans{};
      o << "| " << r.storage << " | " << cell(r.mean.cache_update, 0.0) << " | "
        << cell(r.mean.traversability, g.traversability) << " | " << cell(r.mean.growing, g.growing)
        << " | " << cell(r.mean.cost_map, g.cost_map) << " | "
        << cell(r.mean.frontiers, g.frontiers) << " | " << cell(r.mean.total(), g.total()) << " | "
        << cell(r.mean.goal_astar, 0.0) << " | " << cell(r.mean.goal_dijkstra, 0.0) << " |\n";
    }
  }
  bool same = true;
  for (const auto& r : report.rows) {
    for (const auto& q : report.rows) {
      if (q.window_side_m == r.window_side_m) same = same && q.result_digest == r.result_digest;
    }
  }
  o << "\nResults identical across storages: " << (same ? "yes" : "NO") << "\n";
  return o.str();
}

}  // namespace burrow::bench
