#pragma once

// `burrow bench paper`: the paper's Tables 1-3 on this machine, with the dense grid, burrow's
// tiled tree and OctoMap beside the paper's quadtree without and with the cache.
//
//  Table 1  one hexapod mission is recorded once from the simulator (poses and scan seeds; the
//           clouds are regenerated bit for bit from them) and replayed through the mapping
//           pipeline of every storage: window (cache) update, insertion, traversability,
//           growing, cost map, frontier detection + clustering. OctoMap inserts the same clouds.
//  Table 2  CPU time (this thread's) the mapping took per second of mission at the sensor rate.
//  Table 3  memory of each representation holding a world's whole floor (its ground-truth floor
//           raster, one measurement per cell) at the map resolution.

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace burrow::bench {

struct PaperBenchConfig {
  std::string world = "outdoor";  // the mission that is recorded and replayed (Tables 1-2)
  std::string robot = "hexapod";
  std::uint64_t seed = 1;
  double path_m = 46.0;            // the recording stops once the robot has walked this far
  double max_sim_time_s = 3600.0;  // or after this long, whichever comes first
  std::size_t max_clouds = 0;      // or after this many clouds (0: no limit)
  // The RGB-D camera's depth mode (an RGB-D robot only): the D435's 424 x 240, so that every
  // cloud has more than the paper's 60 000 points even where part of the view is sky (the
  // profile's 320 x 192 gives 61 440 rays, but not as many points outdoors).
  int camera_columns = 424;
  int camera_rows = 240;
  // Table 3: built-in worlds, then every mesh file (.dae, .obj, .stl, .ply) in mesh_dir when the
  // folder is given and exists.
  std::vector<std::string> memory_worlds = {"entrance", "network"};
  std::filesystem::path mesh_dir;
  // A dense grid whose bounding box has more cells than this is not allocated: its memory is
  // the bounding box times its 9 B a cell (what it would allocate), and the row says so.
  std::int64_t max_grid_cells = 60'000'000;
};

// One row of Table 1: a process of one storage, milliseconds per cloud.
struct StepRow {
  std::string process;
  std::string storage;
  double mean_ms = 0.0;
  double p95_ms = 0.0;
  double max_ms = 0.0;
};

struct CpuRow {
  std::string storage;
  double cpu_s = 0.0;        // thread CPU time of the whole replay
  double cpu_percent = 0.0;  // cpu_s / mission duration * 100
};

struct MemoryRow {
  std::string world;
  std::string representation;
  std::size_t known_cells = 0;
  std::size_t bytes = 0;
  double bytes_per_cell = 0.0;  // per known cell
  double total_mb = 0.0;        // 1 MB = 10^6 B
  bool computed = false;        // grid only: bounding box x 9 B, not allocated
};

// A storage's map content after a part of the run (map/checksum.h content_checksum).
struct ChecksumRow {
  std::string part;  // "replay" or the Table 3 world
  std::string storage;
  std::uint64_t checksum = 0;
  std::size_t known_cells = 0;
};

struct PaperBenchReport {
  PaperBenchConfig config;
  std::string machine;  // CPU model and core count
  // The recording.
  std::size_t clouds = 0;
  double mission_s = 0.0;  // clouds / sensor rate
  double path_m = 0.0;
  std::size_t min_points = 0;
  double mean_points = 0.0;
  double resolution = 0.0;
  double seconds = 0.0;  // wall time of the whole benchmark
  std::vector<StepRow> table1;
  std::vector<CpuRow> table2;
  std::vector<MemoryRow> table3;
  std::vector<ChecksumRow> checksums;
  std::vector<std::string> notes;  // skipped worlds and the like
};

// Runs everything; the mission recording is written to out_dir/recording.csv. Throws
// std::invalid_argument for a bad config and std::runtime_error when a replayed cloud differs
// from the recorded one.
PaperBenchReport run_paper_benchmark(const PaperBenchConfig& config,
                                     const std::filesystem::path& out_dir,
                                     const std::function<void(const std::string&)>& progress = {});

// table1.csv, table2.csv, table3.csv, checksums.csv, results.md, table1.png, table3.png.
void write_paper_outputs(const PaperBenchReport& report, const std::filesystem::path& out_dir);

// "<model name> (N cores)" from /proc/cpuinfo, or "unknown CPU".
std::string describe_machine();

}  // namespace burrow::bench
