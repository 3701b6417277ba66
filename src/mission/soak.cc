#include "burrow/mission/soak.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <stdexcept>

#include "burrow/control/path_follower.h"
#include "burrow/explore/explorer.h"
#include "burrow/map/checksum.h"
#include "burrow/mission/mission_json.h"
#include "burrow/mission/mission_loop.h"
#include "burrow/mission/simulation.h"
#include "burrow/report/outputs.h"

namespace burrow::mission {
namespace {

using Clock = std::chrono::steady_clock;
constexpr double kMiB = 1024.0 * 1024.0;
constexpr int kBlocks = 10;  // the latency is summarised per tenth of the target distance

constexpr std::size_t kSteps = 9;  // explore::StepTimings' steps

// The state of the run at the end of a tenth.
struct Snapshot {
  double t = 0.0;
  double distance_m = 0.0;
  std::size_t known_cells = 0;
  std::size_t map_bytes = 0;
  std::size_t resident_bytes = 0;
  std::size_t route_nodes = 0;
  std::size_t remembered_frontiers = 0;
};

// Bytes held by the explorer's records that grow with what the robot has driven and decided
// rather than with the map: the step-time summaries (explore::Stats, bounded), route nodes (laid
// with the area driven), remembered frontiers, every decision. Element storage only
// (vector capacities), no allocator overhead.
struct ExplorerRecords {
  std::size_t step_timings = 0;
  std::size_t route_graph = 0;
  std::size_t frontier_memory = 0;
  std::size_t decisions = 0;
  std::size_t total() const { return step_timings + route_graph + frontier_memory + decisions; }
};

template <class Explorer>
ExplorerRecords explorer_records(const Explorer& explorer) {
  ExplorerRecords r;
  explorer.timings().for_each(
      [&](const char*, const explore::Stats& st) { r.step_timings += st.memory_bytes(); });
  const auto& nodes = explorer.route_graph().nodes();
  r.route_graph = nodes.capacity() * sizeof(explore::RouteNode);
  for (const explore::RouteNode& n : nodes) r.route_graph += n.links.capacity() * sizeof(int);
  const auto& frontiers = explorer.memory().frontiers();
  r.frontier_memory = frontiers.capacity() * sizeof(explore::RememberedFrontier);
  for (const explore::RememberedFrontier& f : frontiers) {
    r.frontier_memory += f.cells.capacity() * sizeof(map::CellIndex);
  }
  r.decisions = explorer.goals().capacity() * sizeof(explore::Decision);
  return r;
}

// The scans of one tenth of the target distance: their latency, and the run's state at the end.
struct Block {
  int index = 0;
  double from_m = 0.0;  // distance at its first scan
  double from_s = 0.0;  // sim time at its first scan
  Snapshot end;
  std::size_t scans = 0;
  double wall_p50 = 0.0, wall_p99 = 0.0, wall_max = 0.0;
  double cpu_p50 = 0.0, cpu_p99 = 0.0;
  double wall_mean = 0.0;
  // The explorer's step timings over the tenth's scans (explore::StepTimings::for_each order).
  struct Step {
    std::size_t count = 0;
    double total_ms = 0.0, p99_ms = 0.0, max_ms = 0.0;
  };
  std::array<Step, kSteps> steps{};
};

// Collects the scans of the current tenth; its samples are dropped when the tenth is closed
// (the vectors keep their capacity, so memory stays bounded by one tenth's scans).
class BlockRecorder {
 public:
  explicit BlockRecorder(double target_m) : length_m_(target_m / kBlocks) {}

  // Whether a scan at this distance belongs to another tenth than the open one.
  bool ends_at(double distance_m) const {
    return !wall_.empty() && tenth(distance_m) != open_.index;
  }

  void add(double distance_m, double t, const ScanLatency& latency) {
    if (wall_.empty()) {
      open_ = {};
      open_.index = tenth(distance_m);
      open_.from_m = distance_m;
      open_.from_s = t;
    }
    wall_.push_back(latency.wall_ms);
    cpu_.push_back(latency.cpu_ms);
  }

  // Takes the samples the explorer's step timings gained since the last call into the open
  // tenth's. A step gains at most one sample a scan; should it gain more between two calls, each
  // is counted at their mean.
  template <class Explorer>
  void observe_steps(const Explorer& explorer) {
    std::size_t k = 0;
    explorer.timings().for_each([&](const char*, const explore::Stats& st) {
      if (k >= kSteps) return;
      const std::size_t gained = st.count() - seen_[k].count;
      if (gained == 1) {
        steps_[k].add(st.last());
      } else if (gained > 1) {
        const double mean = (st.total() - seen_[k].total) / static_cast<double>(gained);
        for (std::size_t n = 0; n < gained; ++n) steps_[k].add(mean);
      }
      seen_[k] = {st.count(), st.total()};
      ++k;
    });
  }

  void close(const Snapshot& end) {
    if (wall_.empty()) return;
    for (std::size_t k = 0; k < kSteps; ++k) {
      open_.steps[k] = {steps_[k].count(), steps_[k].total(), steps_[k].percentile(0.99),
                        steps_[k].max()};
      steps_[k] = {};
    }
    std::sort(wall_.begin(), wall_.end());
    std::sort(cpu_.begin(), cpu_.end());
    open_.end = end;
    open_.scans = wall_.size();
    open_.wall_p50 = sorted_percentile(wall_, 0.5);
    open_.wall_p99 = sorted_percentile(wall_, 0.99);
    open_.wall_max = wall_.back();
    double sum = 0.0;
    for (const double w : wall_) sum += w;
    open_.wall_mean = sum / static_cast<double>(wall_.size());
    open_.cpu_p50 = sorted_percentile(cpu_, 0.5);
    open_.cpu_p99 = sorted_percentile(cpu_, 0.99);
    blocks_.push_back(open_);
    wall_.clear();
    cpu_.clear();
  }

  const std::vector<Block>& blocks() const { return blocks_; }

 private:
  int tenth(double distance_m) const {
    return std::clamp(static_cast<int>(distance_m / length_m_), 0, kBlocks - 1);
  }

  double length_m_;
  Block open_;
  std::vector<double> wall_, cpu_;
  std::array<explore::Stats, kSteps> steps_;
  struct Seen {
    std::size_t count = 0;
    double total = 0.0;
  };
  std::array<Seen, kSteps> seen_{};
  std::vector<Block> blocks_;
};

// What the tour's driving did.
struct SoakEnd {
  std::string termination = "time_limit";
  std::int64_t legs = 0;            // targets chosen
  std::int64_t replans = 0;         // the robot was blocked: a new path to the same target
  std::int64_t abandoned_legs = 0;  // too many replans or too slow: a new target
  double planned_m = 0.0;           // length of every path planned
  std::optional<double> explorer_finished_at_s;
  std::vector<ExplorerRecords> records;  // one per series row
};

// The tour steers (in the true frame) until the distance is driven, the robot is stuck, or time
// is up; the explorer does its per-scan work on the estimated pose as in a mission.
template <class Explorer>
SoakEnd drive_soak(Simulation& sim, Explorer& explorer, MissionLoop<Explorer>& loop,
                   sim::Tour& tour, double target_m, BlockRecorder& blocks,
                   const SoakProgressCallback& progress) {
  const MissionConfig& config = sim.config();
  const sim::RobotMotion& motion = sim.motion();
  const map::MapGeometry& geometry = tour.geometry();
  control::PathFollower follower(sim.explorer_config().follower);
  SoakEnd end;
  map::CellIndex goal{};
  double leg_deadline = 0.0;
  int leg_replans = 0;
  constexpr int kMaxReplans = 5;
  auto report = [&] {
    if (!progress) return;
    const SeriesRow& row = loop.series().back();
    progress(
        {loop.t(), loop.distance_m(), target_m, row.known_cells, row.resident_bytes, end.legs});
  };
  auto start_leg = [&](bool new_target) {
    const control::Pose2 p = loop.true_planar();
    const std::optional<map::CellIndex> here = tour.nearest_reachable({p.x, p.y}, 1.0);
    if (!here) throw std::logic_error("soak: the robot is more than 1 m off the reachable floor");
    if (new_target) {
      goal = tour.next_target(geometry.centre_of(*here));
      ++end.legs;
      leg_replans = 0;
    }
    const sim::Tour::Path path = tour.plan(*here, goal);
    // The reachable cells are one connected component: a path always exists.
    if (!path.found) throw std::logic_error("soak: no path between two reachable cells");
    follower.set_path(path.waypoints);
    end.planned_m += path.length_m;
    // Three times the time at top speed, plus a minute for turns: slower means the robot is
    // going round in circles somewhere, and another target gets it out.
    leg_deadline = loop.t() + 3.0 * path.length_m / sim.profile().max_speed_mps + 60.0;
  };

  auto snapshot = [&]() -> Snapshot {
    return {loop.t(),
            loop.distance_m(),
            explorer.map().known_cells(),
            explorer.map().memory().bytes,
            resident_bytes(),
            explorer.route_graph().nodes().size(),
            explorer.memory().frontiers().size()};
  };

  double next_blocked_report = config.report_blocked_after_s;
  while (loop.t() < config.max_sim_time_s && loop.distance_m() < target_m) {
    blocks.observe_steps(explorer);
    if (blocks.ends_at(loop.distance_m())) blocks.close(snapshot());
    if (const std::optional<ScanLatency> latency = loop.scan_if_due()) {
      blocks.add(loop.distance_m(), loop.t(), *latency);
      if (explorer.finished() && !end.explorer_finished_at_s) end.explorer_finished_at_s = loop.t();
    }
    if (loop.sample_if_due()) {
      end.records.push_back(explorer_records(explorer));
      report();
    }
    if (follower.finished()) {
      start_leg(true);
    } else if (loop.t() >= leg_deadline) {
      ++end.abandoned_legs;
      start_leg(true);
    }
    const control::Twist cmd = follower.command(loop.true_planar());
    loop.move(cmd);
    if (motion.blocked_time_s() == 0.0) {
      next_blocked_report = config.report_blocked_after_s;
    } else if (motion.blocked_time_s() >= next_blocked_report) {
      ++end.replans;
      if (++leg_replans > kMaxReplans) {
        ++end.abandoned_legs;
        start_leg(true);
      } else {
        start_leg(false);
      }
      next_blocked_report += config.report_blocked_after_s;
    }
    loop.end_tick();
    if (motion.blocked_time_s() > config.stuck_after_s) {
      end.termination = "stuck";
      break;
    }
  }
  if (loop.distance_m() >= target_m) end.termination = "distance";
  blocks.observe_steps(explorer);
  blocks.close(snapshot());
  loop.sample();
  end.records.push_back(explorer_records(explorer));
  report();
  return end;
}

double bytes_per_cell(const SeriesRow& r) {
  return r.known_cells == 0 ? 0.0
                            : static_cast<double>(r.map_bytes) / static_cast<double>(r.known_cells);
}

std::string format(const char* fmt, auto... args) {
  char buf[512];
  std::snprintf(buf, sizeof buf, fmt, args...);
  return buf;
}

// The verdict: each criterion's figures and whether it holds.
nlohmann::json judge(const std::vector<SeriesRow>& rows,
                     const std::vector<ExplorerRecords>& records, const std::vector<Block>& blocks,
                     const SoakCriteria& c, std::vector<std::string>& lines, bool& flat) {
  nlohmann::json v;
  flat = true;
  if (rows.size() < 2 || blocks.empty()) {
    lines.push_back("verdict: not enough data");
    flat = false;
    v["flat"] = false;
    return v;
  }
  const SeriesRow& first = rows.front();
  const SeriesRow& last = rows.back();
  std::size_t h = 0;
  while (h + 1 < rows.size() && rows[h].distance_m < last.distance_m / 2.0) ++h;
  const SeriesRow& half = rows[h];

  // Bytes per known cell.
  const double bpc_half = bytes_per_cell(half);
  double bpc_max = 0.0;
  for (std::size_t k = h; k < rows.size(); ++k) {
    bpc_max = std::max(bpc_max, bytes_per_cell(rows[k]));
  }
  const bool bpc_ok = bpc_max <= (1.0 + c.bytes_per_cell_rise) * bpc_half;
  v["bytes_per_known_cell"] = {{"half_way_distance_m", half.distance_m},
                               {"at_half_way", bpc_half},
                               {"max_in_last_half", bpc_max},
                               {"at_end", bytes_per_cell(last)},
                               {"limit_rise", c.bytes_per_cell_rise},
                               {"flat", bpc_ok}};
  lines.push_back(format(
      "bytes per known cell: %.2f at half-way (%.0f m), at most %.2f in the last half, %.2f at the "
      "end (limit +%.0f %%): %s",
      bpc_half, half.distance_m, bpc_max, bytes_per_cell(last), 100.0 * c.bytes_per_cell_rise,
      bpc_ok ? "flat" : "NOT flat"));

  // Map memory only with known cells.
  std::size_t grew_alone = 0;
  for (std::size_t k = 1; k < rows.size(); ++k) {
    if (rows[k].known_cells <= rows[k - 1].known_cells &&
        rows[k].map_bytes > rows[k - 1].map_bytes) {
      ++grew_alone;
    }
  }
  v["map_growth_without_new_cells_rows"] = grew_alone;
  lines.push_back(format("rows where the map's memory grew without new known cells: %zu: %s",
                         grew_alone, grew_alone == 0 ? "ok" : "NOT ok"));

  // Resident memory against the map.
  auto mib = [](std::size_t a, std::size_t b) {
    return (static_cast<double>(a) - static_cast<double>(b)) / kMiB;
  };
  const double rss_half = mib(last.resident_bytes, half.resident_bytes);
  const double map_half = mib(last.map_bytes, half.map_bytes);
  const double unexplained = rss_half - map_half;
  const bool rss_ok = unexplained <= c.unexplained_rss_mib;
  // What of it the explorer's growing records account for.
  const ExplorerRecords& rec_half = records[std::min(h, records.size() - 1)];
  const ExplorerRecords& rec_last = records.back();
  const double records_half = mib(rec_last.total(), rec_half.total());
  v["resident_memory"] = {
      {"rss_growth_last_half_mib", rss_half},
      {"map_growth_last_half_mib", map_half},
      {"unexplained_last_half_mib", unexplained},
      {"explorer_records_growth_last_half_mib", records_half},
      {"step_timings_growth_last_half_mib", mib(rec_last.step_timings, rec_half.step_timings)},
      {"route_graph_growth_last_half_mib", mib(rec_last.route_graph, rec_half.route_graph)},
      {"frontier_memory_growth_last_half_mib",
       mib(rec_last.frontier_memory, rec_half.frontier_memory)},
      {"rest_last_half_mib", unexplained - records_half},
      {"rss_growth_whole_run_mib", mib(last.resident_bytes, first.resident_bytes)},
      {"map_growth_whole_run_mib", mib(last.map_bytes, first.map_bytes)},
      {"limit_mib", c.unexplained_rss_mib},
      {"ok", rss_ok}};
  lines.push_back(format(
      "resident memory over the last half: %+.1f MiB, map %+.1f MiB, not explained by the map "
      "%+.1f MiB (limit %.0f MiB), of which the explorer's records %+.1f MiB (step times %+.1f, "
      "route graph %+.1f, frontier memory %+.1f), the rest %+.1f MiB; whole run %+.1f MiB, map "
      "%+.1f MiB: %s",
      rss_half, map_half, unexplained, c.unexplained_rss_mib, records_half,
      mib(rec_last.step_timings, rec_half.step_timings),
      mib(rec_last.route_graph, rec_half.route_graph),
      mib(rec_last.frontier_memory, rec_half.frontier_memory), unexplained - records_half,
      mib(last.resident_bytes, first.resident_bytes), mib(last.map_bytes, first.map_bytes),
      rss_ok ? "ok" : "NOT ok"));

  // Latency of the last tenth against the run's typical tenth. The first tenth is no reference:
  // it starts from an empty map with frontiers all round, where decisions price many goals.
  std::vector<double> wall_p99, cpu_p99;
  for (const Block& b : blocks) {
    wall_p99.push_back(b.wall_p99);
    cpu_p99.push_back(b.cpu_p99);
  }
  std::sort(wall_p99.begin(), wall_p99.end());
  std::sort(cpu_p99.begin(), cpu_p99.end());
  const double median = sorted_percentile(wall_p99, 0.5);
  const double cpu_median = sorted_percentile(cpu_p99, 0.5);
  const Block& b0 = blocks.front();
  const Block& b1 = blocks.back();
  const double ratio = median > 0.0 ? b1.wall_p99 / median : 0.0;
  const double cpu_ratio = cpu_median > 0.0 ? b1.cpu_p99 / cpu_median : 0.0;
  const bool judged = blocks.size() >= 2;
  const bool p99_ok = judged && ratio <= c.p99_ratio;
  v["p99_latency"] = {{"first_tenth_ms", b0.wall_p99},    {"median_tenth_ms", median},
                      {"last_tenth_ms", b1.wall_p99},     {"ratio", ratio},
                      {"first_tenth_cpu_ms", b0.cpu_p99}, {"median_tenth_cpu_ms", cpu_median},
                      {"last_tenth_cpu_ms", b1.cpu_p99},  {"cpu_ratio", cpu_ratio},
                      {"limit_ratio", c.p99_ratio},       {"flat", p99_ok}};
  lines.push_back(format(
      "p99 step latency per tenth of the distance: first %.1f ms, median %.1f ms, last %.1f ms "
      "(last / median x%.2f, limit x%.1f); thread CPU %.1f, %.1f, %.1f ms (x%.2f): %s",
      b0.wall_p99, median, b1.wall_p99, ratio, c.p99_ratio, b0.cpu_p99, cpu_median, b1.cpu_p99,
      cpu_ratio, p99_ok ? "flat" : (judged ? "NOT flat" : "NOT judged (one tenth only)")));

  flat = bpc_ok && grew_alone == 0 && rss_ok && p99_ok;
  v["flat"] = flat;
  lines.push_back(std::string("verdict: ") +
                  (flat ? "flat (no growth beyond the map, no slow-down)" : "NOT flat"));
  return v;
}

const char* const kSeriesFields[] = {
    "sim_time_s",  "distance_m",           "known_cells",
    "map_bytes",   "bytes_per_known_cell", "resident_bytes",
    "coverage",    "window_scans",         "step_ms_p50",
    "step_ms_p99", "step_ms_max",          "cpu_ms_p99",
    "route_nodes", "remembered_frontiers", "explorer_records_bytes"};

nlohmann::json series_row_json(const SeriesRow& r, const ExplorerRecords& e) {
  return {r.sim_time_s,      r.distance_m,           r.known_cells, r.map_bytes,
          bytes_per_cell(r), r.resident_bytes,       r.coverage,    r.window_scans,
          r.step_ms_p50,     r.step_ms_p99,          r.step_ms_max, r.cpu_ms_p99,
          r.route_nodes,     r.remembered_frontiers, e.total()};
}

void write_csv(const std::filesystem::path& path, const std::vector<SeriesRow>& rows,
               const std::vector<ExplorerRecords>& records) {
  std::ofstream csv(path);
  for (std::size_t k = 0; k < std::size(kSeriesFields); ++k) {
    csv << (k ? "," : "") << kSeriesFields[k];
  }
  csv << '\n';
  csv.precision(10);
  for (std::size_t k = 0; k < rows.size(); ++k) {
    const SeriesRow& r = rows[k];
    csv << r.sim_time_s << ',' << r.distance_m << ',' << r.known_cells << ',' << r.map_bytes << ','
        << bytes_per_cell(r) << ',' << r.resident_bytes << ',' << r.coverage << ','
        << r.window_scans << ',' << r.step_ms_p50 << ',' << r.step_ms_p99 << ',' << r.step_ms_max
        << ',' << r.cpu_ms_p99 << ',' << r.route_nodes << ',' << r.remembered_frontiers << ','
        << records[k].total() << '\n';
  }
  if (!csv) throw std::runtime_error("cannot write " + path.string());
}

// Where each tenth's time went: the explorer's own step timings (explore::StepTimings) over the
// tenth's scans, and what integrate + decide took beyond them (forgetting closed frontiers, the
// pose guard, the loop's bookkeeping) per scan.
template <class Explorer>
nlohmann::json tenth_steps_json(const Explorer& explorer, const std::vector<Block>& blocks) {
  std::vector<std::string> names;
  explorer.timings().for_each(
      [&](const char* name, const explore::Stats&) { names.emplace_back(name); });
  nlohmann::json out = nlohmann::json::array();
  for (const Block& b : blocks) {
    nlohmann::json steps = nlohmann::json::object();
    double per_scan_sum = 0.0;
    for (std::size_t k = 0; k < names.size() && k < kSteps; ++k) {
      const Block::Step& st = b.steps[k];
      steps[names[k]] = {
          {"count", st.count},
          {"mean_ms", st.count == 0 ? 0.0 : st.total_ms / static_cast<double>(st.count)},
          {"p99_ms", st.p99_ms},
          {"max_ms", st.max_ms}};
      per_scan_sum += b.scans ? st.total_ms / static_cast<double>(b.scans) : 0.0;
    }
    out.push_back({{"tenth", b.index},
                   {"scan_mean_ms", b.wall_mean},
                   {"other_ms_per_scan", b.wall_mean - per_scan_sum},
                   {"steps", steps}});
  }
  return out;
}

}  // namespace

SoakResult run_soak(const SoakConfig& requested, const std::filesystem::path& out_dir,
                    const SoakProgressCallback& progress) {
  if (!(std::isfinite(requested.distance_m) && requested.distance_m > 0.0)) {
    throw std::invalid_argument("soak distance must be a positive number of metres");
  }
  if (requested.mission.resume_from) throw std::invalid_argument("a soak cannot resume");
  MissionConfig config = requested.mission;
  config.autosave_period_s = 0.0;
  config.max_sim_time_s = requested.max_sim_time_s.value_or(5.0 * requested.distance_m /
                                                            mission_profile(config).max_speed_mps);
  validate(config);
  sim::TourConfig tour_config = requested.tour;
  tour_config.seed = config.seed * 0xd1b54a32d192ed03ULL + 0x70u;
  sim::validate(tour_config);
  const auto wall_start = Clock::now();
  Simulation sim(config);
  sim::Tour tour(sim.truth(), tour_config);
  const auto wall_setup = Clock::now();
  const explore::ExplorerConfig& ecfg = sim.explorer_config();
  std::filesystem::create_directories(out_dir);

  SoakResult result;
  explore::Explorer explorer(ecfg, config.storage);
  MissionLoop<explore::Explorer> loop(sim, explorer);
  BlockRecorder blocks(requested.distance_m);
  const SoakEnd end = drive_soak(sim, explorer, loop, tour, requested.distance_m, blocks, progress);
  const double wall_s = std::chrono::duration<double>(Clock::now() - wall_start).count();
  const auto& rows = loop.series();
  const auto& map = explorer.map();

  nlohmann::json& rep = result.report;
  rep["config"] = soak_report_config(sim, requested.distance_m, tour_config);
  nlohmann::json totals = {
      {"termination", end.termination},
      {"sim_time_s", loop.t()},
      {"wall_time_s", wall_s},
      {"setup_wall_time_s", std::chrono::duration<double>(wall_setup - wall_start).count()},
      {"distance_m", loop.distance_m()},
      {"scans", loop.scans()},
      {"decisions", explorer.decision_count()},
      {"legs", end.legs},
      {"replans", end.replans},
      {"abandoned_legs", end.abandoned_legs},
      {"planned_m", end.planned_m},
      {"blocked_steps", loop.blocked_steps()},
      {"coverage", loop.coverage()},
      // As in a mission's report.json: what the sensor measured, placed with the true pose,
      // and how far the estimate the map was drawn with had drifted.
      {"observed_coverage", loop.observed_coverage()},
      {"localization", loop.localization_json()},
      {"reachable_area_m2", sim.truth().reachable_area_m2()},
      {"reachable_cells", sim.truth().reachable_cells()},
      {"map", report::map_summary_json(map)},
      {"resident_bytes_first", rows.front().resident_bytes},
      {"resident_bytes_last", rows.back().resident_bytes},
      {"poses_rejected", explorer.pose_guard().stats().rejected()},
      {"route_nodes", explorer.route_graph().nodes().size()},
      {"remembered_frontiers", explorer.memory().frontiers().size()},
      {"explorer_records_bytes",
       {{"step_timings", end.records.back().step_timings},
        {"route_graph", end.records.back().route_graph},
        {"frontier_memory", end.records.back().frontier_memory},
        {"decisions", end.records.back().decisions}}}};
  totals["explorer_finished_at_s"] =
      end.explorer_finished_at_s ? nlohmann::json(*end.explorer_finished_at_s) : nlohmann::json();
  rep["totals"] = totals;
  rep["criteria"] = {{"bytes_per_cell_rise", requested.criteria.bytes_per_cell_rise},
                     {"unexplained_rss_mib", requested.criteria.unexplained_rss_mib},
                     {"p99_ratio", requested.criteria.p99_ratio}};
  rep["verdict"] =
      judge(rows, end.records, blocks.blocks(), requested.criteria, result.verdict, result.flat);
  rep["verdict_lines"] = result.verdict;
  // Per tenth of the target distance: where it started, the state at its end, and the
  // latency of its scans.
  rep["tenths_fields"] = {
      "tenth",       "from_m",      "from_s",         "to_m",        "to_s",
      "known_cells", "map_bytes",   "resident_bytes", "route_nodes", "remembered_frontiers",
      "scans",       "step_ms_p50", "step_ms_p99",    "step_ms_max", "cpu_ms_p50",
      "cpu_ms_p99"};
  nlohmann::json tenths = nlohmann::json::array();
  for (const Block& b : blocks.blocks()) {
    tenths.push_back({b.index, b.from_m, b.from_s, b.end.distance_m, b.end.t, b.end.known_cells,
                      b.end.map_bytes, b.end.resident_bytes, b.end.route_nodes,
                      b.end.remembered_frontiers, b.scans, b.wall_p50, b.wall_p99, b.wall_max,
                      b.cpu_p50, b.cpu_p99});
  }
  rep["tenths"] = tenths;
  rep["tenth_steps"] = tenth_steps_json(explorer, blocks.blocks());
  rep["series_fields"] = kSeriesFields;
  nlohmann::json series = nlohmann::json::array();
  for (std::size_t k = 0; k < rows.size(); ++k) {
    series.push_back(series_row_json(rows[k], end.records[k]));
  }
  rep["series"] = series;
  write_csv(out_dir / "soak.csv", rows,
            end.records);  // the series again, for a spreadsheet or a plot
  const std::string text = result.report.dump(1) + "\n";
  {
    std::ofstream out(out_dir / "soak.json");
    out << text;
    if (!out) throw std::runtime_error("cannot write " + (out_dir / "soak.json").string());
  }
  return result;
}

}  // namespace burrow::mission
