#include "paper_benchmark.h"

#include <octomap/OcTree.h>
#include <time.h>

#include <algorithm>
#include <bit>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <optional>
#include <stdexcept>
#include <thread>
#include <variant>

#include "burrow/explore/explorer.h"
#include "burrow/explore/stats.h"
#include "burrow/map/checksum.h"
#include "burrow/map/elevation_map.h"
#include "burrow/map/storage_kind.h"
#include "burrow/mission/mission.h"
#include "burrow/robot/robot_profile.h"
#include "burrow/sim/builtin_worlds.h"
#include "burrow/sim/ground_truth.h"
#include "burrow/sim/mesh_loader.h"
#include "burrow/sim/sim_sensors.h"

namespace burrow::bench {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

// CPU time of the calling thread, seconds: what Table 2 counts (no other thread runs mapping).
double thread_cpu_s() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

// Order-dependent digest of a cloud's exact bits: the replay regenerates every cloud and checks
// that it is the one the mission saw.
std::uint64_t cloud_hash(const sensor::PointCloud& cloud) {
  std::uint64_t h = map::mix64(cloud.size());
  for (const auto& p : cloud.points) {
    const std::uint64_t xy = static_cast<std::uint64_t>(std::bit_cast<std::uint32_t>(p.x())) << 32 |
                             std::bit_cast<std::uint32_t>(p.y());
    h = map::mix64(h ^ xy) + std::bit_cast<std::uint32_t>(p.z());
  }
  return h;
}

control::Pose2 pose2_of(const sensor::Pose& p) {
  const Eigen::Vector3d x = p.rotation().col(0);
  return {p.translation().x(), p.translation().y(), std::atan2(x.y(), x.x())};
}

// One scan of the recorded mission: enough to regenerate its cloud and map it as the mission did.
struct RecordedScan {
  double t = 0.0;
  std::int64_t index = 0;
  sensor::Pose true_sensor = sensor::Pose::Identity();
  sensor::Pose est_sensor = sensor::Pose::Identity();
  sensor::Pose est_body = sensor::Pose::Identity();
  std::size_t points = 0;
  std::uint64_t hash = 0;
};

// run_mission has no stop hook: the recorder throws this once the path is long enough.
struct RecordingComplete {};

// The robot's sensor with the benchmark's camera mode.
robot::SensorSpec sensor_spec(const PaperBenchConfig& c) {
  robot::SensorSpec spec = robot::robot_profile(c.robot).sensor;
  if (auto* camera = std::get_if<robot::RgbdCameraSpec>(&spec)) {
    camera->columns = c.camera_columns;
    camera->rows = c.camera_rows;
  }
  return spec;
}

mission::MissionConfig mission_config(const PaperBenchConfig& c) {
  mission::MissionConfig mc;
  mc.world = c.world;
  mc.robot = c.robot;
  mc.seed = c.seed;
  mc.max_sim_time_s = c.max_sim_time_s;
  mc.storage = map::StorageKind::kTiled;
  // The paper's mission: its goal rule, whatever the missions' default.
  mc.options.strategy = explore::Strategy::kPaper;
  mc.sensor = sensor_spec(c);
  return mc;
}

// The scan seed run_mission uses for scan `index`.
std::uint64_t scan_seed(std::uint64_t mission_seed, std::int64_t index) {
  return mission_seed * 0x9e3779b97f4a7c15ULL + static_cast<std::uint64_t>(index);
}

std::vector<RecordedScan> record_mission(const PaperBenchConfig& c, const fs::path& scratch,
                                         double& walked) {
  std::vector<RecordedScan> scans;
  std::optional<Eigen::Vector2d> last;
  walked = 0.0;
  try {
    mission::run_mission(mission_config(c), scratch, {}, [&](const mission::ScanRecord& r) {
      const sensor::Pose body = r.true_sensor_pose * r.sensor_mount.inverse();
      const Eigen::Vector2d p = body.translation().head<2>();
      if (last) walked += (p - *last).norm();
      last = p;
      if (walked >= c.path_m || (c.max_clouds > 0 && scans.size() >= c.max_clouds)) {
        throw RecordingComplete{};
      }
      scans.push_back({r.t, r.index, r.true_sensor_pose, r.est_sensor_pose, r.est_body_pose,
                       r.cloud->size(), cloud_hash(*r.cloud)});
    });
  } catch (const RecordingComplete&) {
  }
  return scans;
}

void write_pose(std::ostream& o, const sensor::Pose& p) {
  const Eigen::Quaterniond q(p.rotation());
  o << ',' << p.translation().x() << ',' << p.translation().y() << ',' << p.translation().z() << ','
    << q.w() << ',' << q.x() << ',' << q.y() << ',' << q.z();
}

void write_recording(const std::vector<RecordedScan>& scans, const PaperBenchConfig& c,
                     const fs::path& file) {
  std::ofstream o(file);
  o.precision(17);
  o << "# burrow bench paper recording: world " << c.world << ", robot " << c.robot << ", seed "
    << c.seed << "; scan seed = seed * 0x9e3779b97f4a7c15 + index\n";
  o << "index,t,true_x,true_y,true_z,true_qw,true_qx,true_qy,true_qz,est_x,est_y,est_z,est_qw,"
       "est_qx,est_qy,est_qz,body_x,body_y,body_z,body_qw,body_qx,body_qy,body_qz,points,"
       "cloud_hash\n";
  for (const auto& s : scans) {
    o << s.index << ',' << s.t;
    write_pose(o, s.true_sensor);
    write_pose(o, s.est_sensor);
    write_pose(o, s.est_body);
    o << ',' << s.points << ',' << s.hash << '\n';
  }
  if (!o) throw std::runtime_error("cannot write " + file.string());
}

// Per-cloud samples of the Table 1 processes.
struct StepSeries {
  explore::Stats cache_update, traversability, growing, cost_map, frontiers, insert, total;
};

// One storage's mapping pipeline (the explorer's integrate: the paper's mapping steps), behind
// a virtual call so that every storage can take the same cloud in turn.
class Replayer {
 public:
  explicit Replayer(std::string name) : name_(std::move(name)) {}
  virtual ~Replayer() = default;
  const std::string& name() const { return name_; }

  void integrate(const sensor::PointCloud& cloud, const sensor::Pose& sensor_pose,
                 const control::Pose2& robot, double t) {
    const double c0 = thread_cpu_s();
    do_integrate(cloud, sensor_pose, robot, t);
    cpu_s_ += thread_cpu_s() - c0;
    const explore::StepTimings& tm = timings();
    const double w = tm.window_update.last();
    const double ins = tm.insert.last();
    const double tr = tm.traversability.last();
    const double gr = tm.growing.last();
    const double cm = tm.cost_map.last();
    const double fr = tm.frontiers.last() + tm.clustering.last();
    steps_.cache_update.add(w);
    steps_.insert.add(ins);
    steps_.traversability.add(tr);
    steps_.growing.add(gr);
    steps_.cost_map.add(cm);
    steps_.frontiers.add(fr);
    steps_.total.add(w + ins + tr + gr + cm + fr);
  }
  const StepSeries& steps() const { return steps_; }
  double cpu_s() const { return cpu_s_; }
  virtual std::uint64_t checksum() const = 0;
  virtual std::size_t known_cells() const = 0;

 protected:
  virtual void do_integrate(const sensor::PointCloud& cloud, const sensor::Pose& sensor_pose,
                            const control::Pose2& robot, double t) = 0;
  virtual const explore::StepTimings& timings() const = 0;

 private:
  std::string name_;
  StepSeries steps_;
  double cpu_s_ = 0.0;
};

class ExplorerReplayer final : public Replayer {
 public:
  ExplorerReplayer(std::string name, const explore::ExplorerConfig& config, map::StorageKind kind)
      : Replayer(std::move(name)), explorer_(config, kind) {}
  std::uint64_t checksum() const override { return map::content_checksum(explorer_.map()); }
  std::size_t known_cells() const override { return explorer_.map().known_cells(); }

 private:
  void do_integrate(const sensor::PointCloud& cloud, const sensor::Pose& sensor_pose,
                    const control::Pose2& robot, double t) override {
    explorer_.integrate(cloud, sensor_pose, robot, t);
  }
  const explore::StepTimings& timings() const override { return explorer_.timings(); }
  explore::Explorer explorer_;
};

std::unique_ptr<Replayer> make_replayer(map::StorageKind kind,
                                        const explore::ExplorerConfig& config) {
  return std::make_unique<ExplorerReplayer>(std::string(map::storage_name(kind)), config, kind);
}

// OctoMap as its users run it: every cloud in the map frame, ray cast from the sensor origin
// (free space along each ray, the end point occupied), up to the sensor's range.
class OctomapPeer {
 public:
  OctomapPeer(double resolution, double max_range) : tree_(resolution), max_range_(max_range) {}

  void insert(const sensor::PointCloud& cloud, const sensor::Pose& sensor_pose) {
    const double c0 = thread_cpu_s();
    octomap::Pointcloud pc;
    pc.reserve(cloud.size());
    for (const auto& p : cloud.points) {
      if (!p.allFinite()) continue;
      const Eigen::Vector3d q = sensor_pose * p.cast<double>();
      pc.push_back(static_cast<float>(q.x()), static_cast<float>(q.y()), static_cast<float>(q.z()));
    }
    const Eigen::Vector3d o = sensor_pose.translation();
    tree_.insertPointCloud(pc,
                           octomap::point3d(static_cast<float>(o.x()), static_cast<float>(o.y()),
                                            static_cast<float>(o.z())),
                           max_range_);
    const double cpu_s = thread_cpu_s() - c0;
    insert_.add(cpu_s * 1e3);  // thread CPU time, as the storages' steps
    cpu_s_ += cpu_s;
  }
  const explore::Stats& insert_ms() const { return insert_; }
  double cpu_s() const { return cpu_s_; }

 private:
  octomap::OcTree tree_;
  double max_range_;
  explore::Stats insert_;
  double cpu_s_ = 0.0;
};

const std::vector<map::StorageKind> kReplayStorages = {
    map::StorageKind::kQuadtree, map::StorageKind::kCachedQuadtree, map::StorageKind::kGrid,
    map::StorageKind::kTiled};

void add_rows(std::vector<StepRow>& rows, const std::string& process, const std::string& storage,
              const explore::Stats& s) {
  rows.push_back({process, storage, s.mean(), s.p95(), s.max()});
}

void replay(const PaperBenchConfig& c, const std::vector<RecordedScan>& scans,
            PaperBenchReport& report, const std::function<void(const std::string&)>& say) {
  const mission::MissionConfig mc = mission_config(c);
  explore::ExplorerConfig ecfg = mission::explorer_config(mc);
  // The paper's mapping: no global frontier memory, no gap bridging and no conflict rule in the
  // fusion (burrow's additions are not in its Table 1).
  ecfg.memory.enabled = false;
  ecfg.terrain.bridge_max_gap_cells = 0;
  ecfg.fusion.conflict_sigmas = 0.0;
  // Table 1 counts the work of each step on one core: the mapping thread's CPU time, which
  // other jobs on a shared machine do not inflate as they do wall time.
  ecfg.timing_clock = explore::TimingClock::kThreadCpu;
  const robot::SensorSpec spec = sensor_spec(c);
  const sim::World world = sim::make_builtin_world(c.world, c.seed);
  const sim::Scanner scanner(spec);
  const double max_range = std::visit([](const auto& s) { return s.max_range_m; }, spec);

  std::vector<std::unique_ptr<Replayer>> replayers;
  for (const auto kind : kReplayStorages) replayers.push_back(make_replayer(kind, ecfg));
  OctomapPeer octomap(ecfg.terrain.resolution, max_range);

  std::size_t min_points = scans.empty() ? 0 : scans.front().points;
  double sum_points = 0.0;
  for (std::size_t k = 0; k < scans.size(); ++k) {
    const RecordedScan& s = scans[k];
    const sensor::PointCloud cloud = scanner.scan(world, s.true_sensor, scan_seed(c.seed, s.index));
    if (cloud_hash(cloud) != s.hash) {
      throw std::runtime_error("bench paper: replayed cloud " + std::to_string(s.index) +
                               " differs from the recorded one");
    }
    min_points = std::min(min_points, cloud.size());
    sum_points += static_cast<double>(cloud.size());
    const control::Pose2 robot = pose2_of(s.est_body);
    // Every storage maps the same cloud in turn; who goes first rotates, so that no storage
    // always finds the cloud warm in the cache.
    const std::size_t n = replayers.size() + 1;
    for (std::size_t r = 0; r < n; ++r) {
      const std::size_t who = (k + r) % n;
      if (who == replayers.size()) {
        octomap.insert(cloud, s.est_sensor);
      } else {
        replayers[who]->integrate(cloud, s.est_sensor, robot, s.t);
      }
    }
    if (say && (k + 1) % 100 == 0) {
      say("replayed " + std::to_string(k + 1) + " / " + std::to_string(scans.size()) + " clouds");
    }
  }
  report.min_points = min_points;
  report.mean_points = scans.empty() ? 0.0 : sum_points / static_cast<double>(scans.size());
  report.resolution = ecfg.terrain.resolution;
  const double rate = scanner.rate_hz();
  report.mission_s = static_cast<double>(scans.size()) / rate;

  const char* processes[] = {"cache_update", "traversability", "growing", "cost_map",
                             "frontiers",    "insert",         "total"};
  for (const char* p : processes) {
    for (const auto& r : replayers) {
      const StepSeries& st = r->steps();
      const std::string proc = p;
      const explore::Stats& s = proc == "cache_update"     ? st.cache_update
                                : proc == "traversability" ? st.traversability
                                : proc == "growing"        ? st.growing
                                : proc == "cost_map"       ? st.cost_map
                                : proc == "frontiers"      ? st.frontiers
                                : proc == "insert"         ? st.insert
                                                           : st.total;
      add_rows(report.table1, proc, r->name(), s);
    }
    if (std::string(p) == "insert") add_rows(report.table1, p, "octomap", octomap.insert_ms());
  }
  for (const auto& r : replayers) {
    report.table2.push_back({r->name(), r->cpu_s(), 100.0 * r->cpu_s() / report.mission_s});
    report.checksums.push_back({"replay", r->name(), r->checksum(), r->known_cells()});
  }
  char cpu[32];
  std::snprintf(cpu, sizeof cpu, "%.2f", 100.0 * octomap.cpu_s() / report.mission_s);
  report.notes.push_back(
      "OctoMap (insertion only, ray casting every point from the sensor origin) used " +
      std::string(cpu) + " % CPU per second of mission (Table 2's measure).");
}

// ---- Table 3 --------------------------------------------------------------------------------

struct FloorSurface {
  std::string name;
  map::MapGeometry geometry{map::kDefaultResolution};
  map::CellIndex start{};
  map::CellBox box{};
  std::vector<map::CellMeasurement> cells;
};

FloorSurface floor_surface(const std::string& name, const sim::World& world, double resolution,
                           const robot::RobotProfile& profile) {
  sim::GroundTruthConfig gtc;
  gtc.resolution = resolution;
  gtc.g_max = profile.g_max_m;
  gtc.robot_radius = profile.radius_m;
  gtc.max_step = profile.max_step_m;
  gtc.min_headroom = profile.clearance_m;
  const sim::GroundTruth truth = sim::compute_ground_truth(world, gtc);
  FloorSurface f;
  f.name = name;
  f.geometry = truth.geometry();
  f.start = truth.start_cell();
  f.box = truth.floor_box();
  f.cells.reserve(static_cast<std::size_t>(truth.floor_cells()));
  // One measurement per floor cell, with the variance of a point seen from 2 m by the camera
  // (what a fused cell typically holds; the value changes no structure's size).
  constexpr float kVariance = 0.005f * 0.005f;
  truth.for_each_floor([&](map::CellIndex c) {
    f.cells.push_back({c, map::HeightMeasurement{*truth.floor_height(c), kVariance}});
  });
  return f;
}

void measure_memory(const FloorSurface& f, const PaperBenchConfig& c, double window_half_m,
                    PaperBenchReport& report) {
  auto row = [&](const std::string& rep, const map::MemoryUsage& m, bool computed = false) {
    MemoryRow r;
    r.world = f.name;
    r.representation = rep;
    r.known_cells = m.known_cells;
    r.bytes = m.bytes;
    r.bytes_per_cell = m.bytes_per_known_cell();
    r.total_mb = static_cast<double>(m.bytes) / 1e6;
    r.computed = computed;
    report.table3.push_back(r);
  };
  const map::WindowConfig window{window_half_m};
  for (const auto kind :
       {map::StorageKind::kGrid, map::StorageKind::kQuadtree, map::StorageKind::kCachedQuadtree,
        map::StorageKind::kTiled, map::StorageKind::kTiledQuantised}) {
    const std::string name(map::storage_name(kind));
    if (kind == map::StorageKind::kGrid && f.box.cells() > c.max_grid_cells) {
      // What DenseGrid would allocate for the floor's bounding box: 4 + 4 + 1 bytes a cell.
      map::MemoryUsage m;
      m.bytes = static_cast<std::size_t>(f.box.cells()) * 9 + sizeof(map::DenseGrid);
      m.known_cells = f.cells.size();
      row(name, m, true);
      continue;
    }
    map::with_storage(kind, f.geometry, window, [&](auto& s) {
      s.update_window(f.start);  // the cached quadtree's cache exists around the robot
      s.fuse_all(f.cells);
      row(name, s.memory());
      if (kind != map::StorageKind::kTiledQuantised) {  // quantised is not bit-for-bit
        report.checksums.push_back({f.name, name, map::content_checksum(s), s.known_cells()});
      }
    });
  }
  // OctoMap holding the same surface: one occupied voxel at each floor cell's height.
  octomap::OcTree tree(f.geometry.resolution());
  for (const auto& m : f.cells) {
    const map::Point2 p = f.geometry.centre_of(m.index);
    tree.updateNode(
        octomap::point3d(static_cast<float>(p.x), static_cast<float>(p.y), m.measurement.height),
        true, true);
  }
  tree.updateInnerOccupancy();
  map::MemoryUsage m;
  m.bytes = tree.memoryUsage();
  m.known_cells = f.cells.size();
  row("octomap", m);
}

bool is_mesh_file(const fs::path& p) {
  std::string ext = p.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char ch) { return static_cast<char>(std::tolower(ch)); });
  return ext == ".dae" || ext == ".obj" || ext == ".stl" || ext == ".ply";
}

void memory_table(const PaperBenchConfig& c, double resolution, double window_half_m,
                  PaperBenchReport& report, const std::function<void(const std::string&)>& say) {
  const robot::RobotProfile profile = robot::robot_profile(c.robot);
  for (const auto& name : c.memory_worlds) {
    if (say) say("memory: " + name);
    const sim::World world = sim::make_builtin_world(name, c.seed);
    measure_memory(floor_surface(name, world, resolution, profile), c, window_half_m, report);
  }
  if (c.mesh_dir.empty()) {
    report.notes.push_back("Real mine meshes: skipped (no --mesh-dir given).");
    return;
  }
  if (!fs::is_directory(c.mesh_dir)) {
    report.notes.push_back("Real mine meshes: skipped (" + c.mesh_dir.string() +
                           " is not a folder).");
    return;
  }
  std::vector<fs::path> meshes;
  for (const auto& e : fs::directory_iterator(c.mesh_dir)) {
    if (e.is_regular_file() && is_mesh_file(e.path())) meshes.push_back(e.path());
  }
  std::sort(meshes.begin(), meshes.end());
  if (meshes.empty()) {
    report.notes.push_back("Real mine meshes: none in " + c.mesh_dir.string() + ".");
  }
  for (const auto& mesh : meshes) {
    const std::string name = mesh.filename().string();
    if (say) say("memory: " + name);
    try {
      const sim::World world = sim::load_world_file(mesh.string());
      measure_memory(floor_surface(name, world, resolution, profile), c, window_half_m, report);
    } catch (const std::exception& e) {
      report.notes.push_back("Real mine mesh " + name + ": skipped (" + e.what() + ").");
    }
  }
}

}  // namespace

std::string describe_machine() {
  std::ifstream in("/proc/cpuinfo");
  std::string model = "unknown CPU";
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("model name", 0) == 0) {
      const auto colon = line.find(':');
      if (colon != std::string::npos) model = line.substr(colon + 2);
      break;
    }
  }
  return model + " (" + std::to_string(std::thread::hardware_concurrency()) + " cores)";
}

PaperBenchReport run_paper_benchmark(const PaperBenchConfig& config, const fs::path& out_dir,
                                     const std::function<void(const std::string&)>& progress) {
  if (!sim::is_builtin_world(config.world)) {
    throw std::invalid_argument("bench paper: the mission world must be a built-in world, not '" +
                                config.world + "'");
  }
  if (!(config.path_m > 0.0)) throw std::invalid_argument("bench paper: --path-m must be > 0");
  for (const auto& w : config.memory_worlds) {
    if (!sim::is_builtin_world(w)) {
      throw std::invalid_argument("bench paper: unknown memory world '" + w + "'");
    }
  }
  const auto start = Clock::now();
  auto say = [&](const std::string& s) {
    if (progress) progress(s);
  };
  PaperBenchReport report;
  report.config = config;
  report.machine = describe_machine();
  fs::create_directories(out_dir);

  say("recording the " + config.robot + " mission on '" + config.world + "'");
  const fs::path scratch = out_dir / "mission";
  const auto scans = record_mission(config, scratch, report.path_m);
  std::error_code ec;
  fs::remove_all(scratch, ec);  // the aborted mission's folder: nothing of interest in it
  if (scans.empty()) throw std::runtime_error("bench paper: the mission recorded no scan");
  report.clouds = scans.size();
  write_recording(scans, config, out_dir / "recording.csv");

  say("replaying " + std::to_string(scans.size()) + " clouds through every storage");
  replay(config, scans, report, say);

  const double window_half = mission::explorer_config(mission_config(config)).window.half_extent_m;
  memory_table(config, report.resolution, window_half, report, say);
  report.seconds = std::chrono::duration<double>(Clock::now() - start).count();
  return report;
}

}  // namespace burrow::bench
