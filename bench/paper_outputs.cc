// The files of `burrow bench paper`: the three tables as CSV, the checksums, results.md (the
// tables beside the paper's numbers and the targets of issue 5) and the two plots.

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>

#include "bar_chart.h"
#include "burrow/io/png_image.h"
#include "paper_benchmark.h"

namespace burrow::bench {
namespace {

namespace fs = std::filesystem;

const std::vector<std::string> kProcesses = {
    "cache_update", "traversability", "growing", "cost_map", "frontiers", "insert", "total"};
const std::vector<std::string> kStorages = {"quadtree", "cached_quadtree", "grid", "tiled"};
const std::vector<std::string> kRepresentations = {"grid",  "quadtree",        "cached_quadtree",
                                                   "tiled", "tiled_quantised", "octomap"};

io::Rgb colour_of(const std::string& name) {
  if (name == "quadtree") return {228, 26, 28};
  if (name == "cached_quadtree") return {255, 127, 0};
  if (name == "grid") return {55, 126, 184};
  if (name == "tiled") return {77, 175, 74};
  if (name == "tiled_quantised") return {152, 78, 163};
  return {110, 110, 110};  // octomap
}
const char* colour_name(const std::string& name) {
  if (name == "quadtree") return "red";
  if (name == "cached_quadtree") return "orange";
  if (name == "grid") return "blue";
  if (name == "tiled") return "green";
  if (name == "tiled_quantised") return "purple";
  return "grey";
}

std::string fmt(const char* f, double v) {
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

void write_file(const fs::path& p, const std::string& text) {
  std::ofstream o(p);
  o << text;
  if (!o) throw std::runtime_error("cannot write " + p.string());
}

const StepRow* find_step(const PaperBenchReport& r, const std::string& process,
                         const std::string& storage) {
  for (const auto& s : r.table1) {
    if (s.process == process && s.storage == storage) return &s;
  }
  return nullptr;
}
const MemoryRow* find_memory(const PaperBenchReport& r, const std::string& world,
                             const std::string& rep) {
  for (const auto& m : r.table3) {
    if (m.world == world && m.representation == rep) return &m;
  }
  return nullptr;
}
double mean_of(const PaperBenchReport& r, const std::string& process, const std::string& s) {
  const StepRow* row = find_step(r, process, s);
  return row ? row->mean_ms : 0.0;
}

std::vector<std::string> worlds_of(const PaperBenchReport& r) {
  std::vector<std::string> w;
  for (const auto& m : r.table3) {
    if (std::find(w.begin(), w.end(), m.world) == w.end()) w.push_back(m.world);
  }
  return w;
}

// The paper's Table 1 (Intel i5 column), ms: no cache, with cache.
const std::map<std::string, std::pair<std::string, std::string>> kPaperTable1 = {
    {"cache_update", {"0.0", "5.2"}}, {"traversability", {"17.5", "1.8"}},
    {"growing", {"19.1", "1.8"}},     {"cost_map", {"17.4", "5.8"}},
    {"frontiers", {"4.8", "0.4"}},    {"insert", {"(17.3)", "(17.0)"}},
    {"total", {"76.1", "32.0"}}};

std::string target_line(bool met, const std::string& what, const std::string& detail) {
  return std::string("- ") + (met ? "**met**" : "**missed**") + ": " + what + " — " + detail + "\n";
}

std::string results_markdown(const PaperBenchReport& r) {
  std::ostringstream o;
  const auto& c = r.config;
  o << "# burrow bench paper: the paper's Tables 1-3 on this machine\n\n";
  o << "Machine: " << r.machine << ". Single-threaded (one thread maps every storage in turn).\n";
  o << "Run took " << fmt("%.0f", r.seconds) << " s wall.\n\n";
  o << "Mission: `" << c.world << "` world, `" << c.robot << "` robot, seed " << c.seed << ", "
    << r.clouds << " clouds at 5 Hz (" << fmt("%.1f", r.mission_s) << " s of mission), path "
    << fmt("%.1f", r.path_m) << " m, " << r.min_points << " points per cloud at least (mean "
    << fmt("%.0f", r.mean_points) << "), resolution " << fmt("%.3f", r.resolution)
    << " m, RGB-D camera at " << c.camera_columns << " x " << c.camera_rows
    << " (a D435 depth mode). Recorded once (recording.csv: poses and scan seeds; each cloud is "
       "regenerated and "
       "checked bit for bit against its recorded hash) and replayed through every storage, the "
       "clouds interleaved so each storage maps cloud k before any maps cloud k+1.\n\n";

  o << "## Table 1: time of each mapping step, ms per cloud (mean)\n\n";
  o << "Each step is timed as the mapping thread's CPU time (CLOCK_THREAD_CPUTIME_ID): the "
       "work of the step on one core, which other jobs on a shared machine do not inflate as they "
       "do wall time (time the thread waits preempted is not counted; cache contention from "
       "other jobs still is). The paper's numbers are its Intel i5-3320M column; its insertion is "
       "not a row of its table, (in brackets) is its total minus its other rows.\n\n";
  o << "| process | paper no cache | paper with cache | quadtree | cached_quadtree | grid | tiled "
       "| octomap |\n|---|---:|---:|---:|---:|---:|---:|---:|\n";
  for (const auto& p : kProcesses) {
    const auto paper = kPaperTable1.at(p);
    o << "| " << p << " | " << paper.first << " | " << paper.second;
    for (const auto& s : kStorages) o << " | " << fmt("%.3f", mean_of(r, p, s));
    const StepRow* oct = find_step(r, p, "octomap");
    o << " | " << (oct ? fmt("%.3f", oct->mean_ms) : std::string("")) << " |\n";
  }
  o << "\np95 / max, ms per cloud:\n\n| process | quadtree | cached_quadtree | grid | tiled | "
       "octomap |\n|---|---:|---:|---:|---:|---:|\n";
  for (const auto& p : kProcesses) {
    o << "| " << p;
    for (const auto& s : kStorages) {
      const StepRow* row = find_step(r, p, s);
      o << " | " << (row ? fmt("%.3f", row->p95_ms) + " / " + fmt("%.3f", row->max_ms) : "");
    }
    const StepRow* oct = find_step(r, p, "octomap");
    o << " | " << (oct ? fmt("%.3f", oct->p95_ms) + " / " + fmt("%.3f", oct->max_ms) : "")
      << " |\n";
  }
  o << "\n`frontiers` is frontier detection + clustering; `total` is the sum of the six rows "
       "per cloud (the paper's total includes insertion). Plot: `table1.png`, one group per "
       "process in the order of the table, bars (and legend squares, left to right) ";
  for (std::size_t k = 0; k < kStorages.size(); ++k) {
    o << (k ? ", " : "") << kStorages[k] << " " << colour_name(kStorages[k]);
  }
  double step_max = 0.0;
  for (const auto& s : kStorages) step_max = std::max(step_max, mean_of(r, "total", s));
  o << " (linear scale from 0, a grey grid line every "
    << fmt("%g", step_max > 0.0 ? linear_tick_step(step_max) : 1.0) << " ms).\n\n";

  o << "## Table 2: CPU time per second of mission at 5 Hz\n\n| storage | paper (i5) | CPU % |\n"
       "|---|---:|---:|\n";
  for (const auto& t : r.table2) {
    const std::string paper = t.storage == "quadtree"          ? "38"
                              : t.storage == "cached_quadtree" ? "18"
                                                               : "";
    o << "| " << t.storage << " | " << paper << " | " << fmt("%.2f", t.cpu_percent) << " |\n";
  }
  o << "\nThread CPU time (CLOCK_THREAD_CPUTIME_ID) of the mapping steps over the replay, "
       "divided by the mission's duration.\n\n";

  o << "## Table 3: memory\n\nEach world's whole floor, as the ground truth rasterises it at "
       "the map resolution (floor discovery from the start with the robot's step and headroom), "
       "one measurement per floor cell, inserted into each representation; OctoMap holds one "
       "occupied voxel at each floor cell's height. Bytes per cell are per known (floor) cell; "
       "1 MB = 10^6 B. The paper: grid 9 B a cell, 58.0 MB; quadtree 64 B a cell, 4.8 MB (its "
       "130 m mine entrance, 7.5 cm).\n\n";
  o << "| world | known cells | representation | B / known cell | total MB |\n"
       "|---|---:|---|---:|---:|\n";
  for (const auto& m : r.table3) {
    o << "| " << m.world << " | " << m.known_cells << " | " << m.representation
      << (m.computed ? " (bounding box x 9 B, not allocated)" : "") << " | "
      << fmt("%.2f", m.bytes_per_cell) << " | " << fmt("%.3f", m.total_mb) << " |\n";
  }
  o << "\nPlot: `table3.png`, one group per world in the order of the table, bars (and legend "
       "squares) ";
  for (std::size_t k = 0; k < kRepresentations.size(); ++k) {
    o << (k ? ", " : "") << kRepresentations[k] << " " << colour_name(kRepresentations[k]);
  }
  o << "; total MB on a log scale, a grid line at every power of ten from 0.01 MB.\n\n";
  for (const auto& n : r.notes) o << "Note: " << n << "\n\n";

  o << "## Checksums\n\nEvery storage's map content (map/checksum.h) after the replay and "
       "after each Table 3 fill (`checksums.csv`; tiled_quantised is not bit-for-bit by "
       "design):\n\n| part | storage | checksum | known cells |\n|---|---|---|---:|\n";
  for (const auto& k : r.checksums) {
    char b[32];
    std::snprintf(b, sizeof b, "%016llx", static_cast<unsigned long long>(k.checksum));
    o << "| " << k.part << " | " << k.storage << " | " << b << " | " << k.known_cells << " |\n";
  }

  o << "\n## Targets (issue 5)\n\n";
  const double q = mean_of(r, "total", "quadtree");
  const double cq = mean_of(r, "total", "cached_quadtree");
  const double g = mean_of(r, "total", "grid");
  const double t = mean_of(r, "total", "tiled");
  o << target_line(cq <= 0.5 * q, "cached_quadtree total <= 0.5 x quadtree total",
                   fmt("%.3f", cq) + " vs " + fmt("%.3f", q) + " ms, ratio " +
                       fmt("%.2f", q > 0 ? cq / q : 0.0) +
                       (cq <= 0.5 * q ? "" : ", over by " + fmt("%.3f", cq - 0.5 * q) + " ms"));
  o << target_line(t <= 1.2 * g, "tiled total <= 1.2 x grid total",
                   fmt("%.3f", t) + " vs " + fmt("%.3f", g) + " ms, ratio " +
                       fmt("%.2f", g > 0 ? t / g : 0.0) +
                       (t <= 1.2 * g ? "" : ", over by " + fmt("%.3f", t - 1.2 * g) + " ms"));
  o << target_line(t <= 3.0, "tiled total <= 3 ms per cloud",
                   fmt("%.3f", t) + " ms" + (t <= 3.0 ? "" : ", over by " + fmt("%.3f", t - 3.0)));
  for (const auto& w : worlds_of(r)) {
    const MemoryRow* mg = find_memory(r, w, "grid");
    const MemoryRow* mq = find_memory(r, w, "quadtree");
    if (mg && mq) {
      const double ratio = mq->total_mb > 0 ? mg->total_mb / mq->total_mb : 0.0;
      o << target_line(ratio >= 5.0,
                       "quadtree much smaller than the grid on " + w +
                           " (the paper: 12.1x; counted as met from 5x)",
                       fmt("%.3f", mq->total_mb) + " vs " + fmt("%.3f", mg->total_mb) + " MB, " +
                           fmt("%.1f", ratio) + "x smaller");
    }
  }
  const MemoryRow* tn = find_memory(r, "network", "tiled");
  const MemoryRow* gn = find_memory(r, "network", "grid");
  if (tn && gn) {
    o << target_line(tn->bytes_per_cell <= 10.0, "tiled <= 10 B per known cell on network",
                     fmt("%.2f", tn->bytes_per_cell) + " B" +
                         (tn->bytes_per_cell <= 10.0
                              ? ""
                              : ", over by " + fmt("%.2f", tn->bytes_per_cell - 10.0) + " B"));
    const double ratio = tn->total_mb > 0 ? gn->total_mb / tn->total_mb : 0.0;
    o << target_line(ratio >= 30.0, "tiled at least 30x smaller than the grid on network",
                     fmt("%.1f", ratio) + "x");
  } else {
    o << "- not checked: the tiled and grid sizes on network (network was not in this run)\n";
  }
  return o.str();
}

}  // namespace

void write_paper_outputs(const PaperBenchReport& r, const fs::path& out) {
  fs::create_directories(out);
  {
    std::ostringstream o;
    o << "process,storage,mean_ms,p95_ms,max_ms\n";
    for (const auto& s : r.table1) {
      o << s.process << ',' << s.storage << ',' << fmt("%.6f", s.mean_ms) << ','
        << fmt("%.6f", s.p95_ms) << ',' << fmt("%.6f", s.max_ms) << '\n';
    }
    write_file(out / "table1.csv", o.str());
  }
  {
    std::ostringstream o;
    o << "storage,cpu_percent\n";
    for (const auto& t : r.table2) o << t.storage << ',' << fmt("%.6f", t.cpu_percent) << '\n';
    write_file(out / "table2.csv", o.str());
  }
  {
    std::ostringstream o;
    o << "world,representation,bytes_per_cell,total_mb\n";
    for (const auto& m : r.table3) {
      o << m.world << ',' << m.representation << ',' << fmt("%.6f", m.bytes_per_cell) << ','
        << fmt("%.6f", m.total_mb) << '\n';
    }
    write_file(out / "table3.csv", o.str());
  }
  {
    std::ostringstream o;
    o << "part,storage,checksum,known_cells\n";
    for (const auto& k : r.checksums) {
      char b[32];
      std::snprintf(b, sizeof b, "%016llx", static_cast<unsigned long long>(k.checksum));
      o << k.part << ',' << k.storage << ',' << b << ',' << k.known_cells << '\n';
    }
    write_file(out / "checksums.csv", o.str());
  }
  write_file(out / "results.md", results_markdown(r));

  std::vector<BarSeries> steps;
  for (const auto& s : kStorages) {
    BarSeries b{s, colour_of(s), {}};
    for (const auto& p : kProcesses) b.values.push_back(mean_of(r, p, s));
    steps.push_back(b);
  }
  io::write_png(out / "table1.png", draw_bar_chart(kProcesses.size(), steps));

  const auto worlds = worlds_of(r);
  if (!worlds.empty()) {
    std::vector<BarSeries> mem;
    for (const auto& rep : kRepresentations) {
      BarSeries b{rep, colour_of(rep), {}};
      for (const auto& w : worlds) {
        const MemoryRow* m = find_memory(r, w, rep);
        b.values.push_back(m ? m->total_mb : 0.0);
      }
      mem.push_back(b);
    }
    BarChartOptions opt;
    opt.log_scale = true;
    io::write_png(out / "table3.png", draw_bar_chart(worlds.size(), mem, opt));
  }
}

}  // namespace burrow::bench
