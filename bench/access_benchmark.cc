#include "access_benchmark.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <random>
#include <sstream>
#include <stdexcept>

#include "burrow/map/checksum.h"
#include "burrow/map/elevation_map.h"
#include "burrow/map/storage_kind.h"
#include "scene_workload.h"
#include "stencil.h"

namespace burrow::bench {
namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

struct Workload {
  const sim::TunnelScene* scene;
  std::vector<map::CellIndex> reads;        // random reads: half known cells, half anywhere
  std::vector<map::CellIndex> window_path;  // robot positions along the tunnels
};

Workload make_workload(const sim::TunnelScene& scene, const AccessBenchConfig& cfg) {
  Workload w{&scene, {}, {}};
  std::mt19937_64 rng(cfg.scene.seed ^ 0x5eedULL);
  const std::int32_t side = scene.geometry.cells_for(cfg.scene.size_m);
  std::uniform_int_distribution<std::size_t> pick(0, scene.cells.size() - 1);
  std::uniform_int_distribution<std::int32_t> any(0, side - 1);
  w.reads.reserve(cfg.random_reads);
  for (std::size_t k = 0; k < cfg.random_reads; ++k) {
    w.reads.push_back(k % 2 == 0 ? scene.cells[pick(rng)] : map::CellIndex{any(rng), any(rng)});
  }
  w.window_path = positions_along_tunnels(scene, cfg.window_spacing_m, cfg.window_positions);
  return w;
}

template <class Storage>
StorageAccessResult measure(const std::string& name, Storage& s, const Workload& w,
                            const AccessBenchConfig& cfg, std::int64_t& window_cells) {
  const sim::TunnelScene& scene = *w.scene;
  StorageAccessResult r;
  r.storage = name;

  // Insertion: the scene in tunnel order, one batch per "cloud"; the window follows the batch
  // (its update is not part of the insertion time).
  double insert_s = 1e300;
  for (int rep = 0; rep < cfg.repeats; ++rep) {
    s.clear();
    insert_s = std::min(insert_s, fill_with_scene(s, scene, cfg.insert_batch, [](auto&& work) {
                          const auto t0 = Clock::now();
                          work();
                          return seconds_since(t0);
                        }));
  }
  r.insert_ns_per_cell = insert_s * 1e9 / static_cast<double>(scene.cells.size());

  // Random reads through the storage's plain lookup.
  double read_s = 1e300;
  double sink = 0.0;
  for (int rep = 0; rep < cfg.repeats; ++rep) {
    const auto t0 = Clock::now();
    for (const auto& c : w.reads) {
      if (auto v = s.find(c)) sink += v->height;
    }
    read_s = std::min(read_s, seconds_since(t0));
  }
  r.random_read_ns = w.reads.empty() ? 0.0 : read_s * 1e9 / static_cast<double>(w.reads.size());
  if (sink == 1234.5) std::puts("");  // keeps the reads observable

  // Window stencil along the tunnels, the window brought up to date first.
  StencilBuffers buf;
  double update_s = 1e300, stencil_s = 1e300;
  std::int64_t cells_total = 0;
  std::int64_t window_total = 0;
  for (int rep = 0; rep < cfg.repeats; ++rep) {
    double tu = 0.0, ts = 0.0;
    std::uint64_t digest = 0;
    cells_total = 0;
    window_total = 0;
    for (const auto& c : w.window_path) {
      const auto t0 = Clock::now();
      s.update_window(c);
      tu += seconds_since(t0);
      const auto t1 = Clock::now();
      const auto view = s.view(s.window());
      std::int64_t cells = 0;
      digest += max_height_difference(view, buf, cells);
      ts += seconds_since(t1);
      cells_total += cells;
      window_total += s.window().cells();
    }
    update_s = std::min(update_s, tu);
    stencil_s = std::min(stencil_s, ts);
    r.stencil_checksum = digest;
  }
  r.window_update_ns_per_cell =
      window_total ? update_s * 1e9 / static_cast<double>(window_total) : 0.0;
  r.window_stencil_ns_per_cell =
      cells_total ? stencil_s * 1e9 / static_cast<double>(cells_total) : 0.0;
  window_cells =
      w.window_path.empty() ? 0 : cells_total / static_cast<std::int64_t>(w.window_path.size());

  if constexpr (requires { s.shrink_to_fit(); }) s.shrink_to_fit();  // the tight bounding box
  const map::MemoryUsage m = s.memory();
  r.known_cells = s.known_cells();
  r.memory_bytes = m.bytes;
  r.bytes_per_known_cell = m.bytes_per_known_cell();
  r.checksum = map::content_checksum(s);
  return r;
}

}  // namespace

AccessBenchReport run_access_benchmark(const AccessBenchConfig& config, const Progress& progress) {
  std::vector<map::StorageKind> kinds;
  for (const auto& name : config.storages) kinds.push_back(map::parse_storage_kind(name));
  auto say = [&](const std::string& s) {
    if (progress) progress(s);
  };
  AccessBenchReport report;
  report.config = config;
  say("generating the tunnel scene");
  const sim::TunnelScene scene = sim::make_tunnel_scene(config.scene);
  report.scene_cells = scene.cells.size();
  report.scene_centreline_m = scene.centreline_length_m;
  const Workload w = make_workload(scene, config);
  const map::WindowConfig window{config.window_half_extent_m};
  for (const map::StorageKind kind : kinds) {
    const std::string name(map::storage_name(kind));
    say("measuring " + name);
    map::with_storage(kind, scene.geometry, window, [&](auto& s) {
      report.results.push_back(measure(name, s, w, config, report.window_cells));
    });
  }
  return report;
}

nlohmann::json to_json(const AccessBenchReport& report) {
  nlohmann::json j;
  const auto& c = report.config;
  j["scene"] = {{"size_m", c.scene.size_m},
                {"tunnel_length_m", report.scene_centreline_m},
                {"width_m", {c.scene.min_width_m, c.scene.max_width_m}},
                {"resolution_m", c.scene.resolution},
                {"seed", c.scene.seed},
                {"cells", report.scene_cells}};
  j["window"] = {{"side_m", 2.0 * c.window_half_extent_m},
                 {"positions", c.window_positions},
                 {"cells_per_window", report.window_cells}};
  j["repeats"] = c.repeats;
  nlohmann::json storages = nlohmann::json::object();
  for (const auto& r : report.results) {
    char sum[32], ssum[32];
    std::snprintf(sum, sizeof sum, "%016llx", static_cast<unsigned long long>(r.checksum));
    std::snprintf(ssum, sizeof ssum, "%016llx",
                  static_cast<unsigned long long>(r.stencil_checksum));
    storages[r.storage] = {{"bytes_per_known_cell", r.bytes_per_known_cell},
                           {"known_cells", r.known_cells},
                           {"memory_bytes", r.memory_bytes},
                           {"insert_ns_per_cell", r.insert_ns_per_cell},
                           {"random_read_ns", r.random_read_ns},
                           {"window_update_ns_per_cell", r.window_update_ns_per_cell},
                           {"window_stencil_ns_per_cell", r.window_stencil_ns_per_cell},
                           {"checksum", sum},
                           {"stencil_checksum", ssum}};
  }
  j["storages"] = storages;
  bool same = true;
  for (const auto& r : report.results) {
    same = same && r.checksum == report.results.front().checksum &&
           r.stencil_checksum == report.results.front().stencil_checksum;
  }
  j["checksums_identical"] = same;
  return j;
}

std::string to_markdown(const AccessBenchReport& report) {
  const StorageAccessResult* grid = nullptr;
  for (const auto& r : report.results) {
    if (r.storage == "grid") grid = &r;
  }
  std::ostringstream o;
  char line[512];
  o << "| storage | B / known cell | insert ns/cell | random read ns | window update ns/cell | "
       "window stencil ns/cell | stencil vs grid | checksum |\n";
  o << "|---|---:|---:|---:|---:|---:|---:|---|\n";
  for (const auto& r : report.results) {
    const double ratio = grid && grid->window_stencil_ns_per_cell > 0
                             ? r.window_stencil_ns_per_cell / grid->window_stencil_ns_per_cell
                             : 0.0;
    std::snprintf(line, sizeof line,
                  "| %s | %.2f | %.1f | %.1f | %.2f | %.2f | %.2fx | %016llx |\n",
                  r.storage.c_str(), r.bytes_per_known_cell, r.insert_ns_per_cell, r.random_read_ns,
                  r.window_update_ns_per_cell, r.window_stencil_ns_per_cell, ratio,
                  static_cast<unsigned long long>(r.checksum));
    o << line;
  }
  return o.str();
}

}  // namespace burrow::bench
