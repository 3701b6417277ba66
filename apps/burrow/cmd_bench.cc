// `burrow bench access`: the map access benchmark (see bench/access_benchmark.h).
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>

#include "access_benchmark.h"
#include "commands.h"
#include "terrain_benchmark.h"

namespace burrow::cli {
namespace {

struct AccessOptions {
  bench::AccessBenchConfig config;
  double tunnel_km = 5.0;
  bool json = false;
  bool quick = false;
  std::string markdown;
  std::string storages;
};

std::vector<std::string> split_commas(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream in(s);
  for (std::string item; std::getline(in, item, ',');) {
    if (!item.empty()) out.push_back(item);
  }
  return out;
}

// Prints the JSON or the Markdown tables, and writes the tables to `markdown` when given.
void print_report(const std::string& table, const nlohmann::json& json, bool as_json,
                  const std::string& markdown) {
  if (as_json) {
    std::cout << json.dump(2) << std::endl;
  } else {
    std::cout << table;
  }
  if (!markdown.empty()) {
    std::ofstream md(markdown);
    md << table;
    if (!md) throw UserError("cannot write " + markdown);
  }
}

void run_access(AccessOptions& o) {
  auto& c = o.config;
  if (o.quick) {
    // A small scene for CI and smoke tests: same measurements, minutes become seconds.
    c.scene.size_m = 200.0;
    o.tunnel_km = 0.6;
    c.window_positions = 40;
    c.random_reads = 100'000;
    c.repeats = 1;
  }
  c.scene.tunnel_length_m = o.tunnel_km * 1000.0;
  if (!o.storages.empty()) c.storages = split_commas(o.storages);
  const auto report = bench::run_access_benchmark(c, [](const std::string& what) {
    std::cerr << "bench access: " << what << "..." << std::endl;
  });
  print_report(bench::to_markdown(report), bench::to_json(report), o.json, o.markdown);
}

struct TerrainOptions {
  bench::TerrainBenchConfig config;
  double tunnel_km = 5.0;
  bool json = false;
  bool quick = false;
  std::string markdown;
  std::string storages;
};

void run_terrain(TerrainOptions& o) {
  auto& c = o.config;
  if (o.quick) {
    c.scene.size_m = 200.0;
    o.tunnel_km = 0.6;
    c.positions = 8;
  }
  c.scene.tunnel_length_m = o.tunnel_km * 1000.0;
  if (!o.storages.empty()) c.storages = split_commas(o.storages);
  const auto report = bench::run_terrain_benchmark(c, [](const std::string& what) {
    std::cerr << "bench terrain: " << what << "..." << std::endl;
  });
  print_report(bench::to_markdown(report), bench::to_json(report), o.json, o.markdown);
}

}  // namespace

void add_bench_command(CLI::App& app) {
  auto* bench = app.add_subcommand("bench", "Benchmarks (results as tables or JSON)");
  bench->require_subcommand(1);

  auto o = std::make_shared<AccessOptions>();
  auto* access = bench->add_subcommand(
      "access", "Map access benchmark on the standard tunnel scene, every storage in one run");
  access->add_flag("--json", o->json, "Print JSON instead of a Markdown table");
  access->add_flag("--quick", o->quick, "Small scene, one repeat (seconds, for CI)");
  access->add_option("--size-m", o->config.scene.size_m, "Side of the square scene, metres")
      ->capture_default_str()
      ->check(finite_number() & CLI::Range(50.0, 20000.0));
  access->add_option("--tunnel-km", o->tunnel_km, "Total tunnel length, km")
      ->capture_default_str()
      ->check(finite_number() & CLI::Range(0.05, 100.0));
  access->add_option("--seed", o->config.scene.seed, "Scene seed")
      ->capture_default_str()
      ->check(unsigned_integer());
  access->add_option("--resolution", o->config.scene.resolution, "Cell size, metres")
      ->capture_default_str()
      ->check(finite_number() & CLI::Range(0.01, 1.0));
  access->add_option("--repeats", o->config.repeats, "Best of this many runs per timing")
      ->capture_default_str()
      ->check(CLI::Range(1, 100));
  access->add_option("--storages", o->storages,
                     "Comma-separated subset of grid,quadtree,cached_quadtree,tiled");
  access->add_option("--markdown", o->markdown, "Also write the Markdown table to this file");
  access->callback([o] { run_access(*o); });

  auto t = std::make_shared<TerrainOptions>();
  auto* terr = bench->add_subcommand(
      "terrain", "Per-scan terrain processes through each storage's window, in one run");
  terr->add_flag("--json", t->json, "Print JSON instead of Markdown tables");
  terr->add_flag("--quick", t->quick, "Small scene, few positions (seconds, for CI)");
  terr->add_option("--tunnel-km", t->tunnel_km, "Total tunnel length, km")
      ->capture_default_str()
      ->check(finite_number() & CLI::Range(0.05, 100.0));
  terr->add_option("--size-m", t->config.scene.size_m, "Side of the square scene, metres")
      ->capture_default_str()
      ->check(finite_number() & CLI::Range(50.0, 20000.0));
  terr->add_option("--seed", t->config.scene.seed, "Scene seed")
      ->capture_default_str()
      ->check(unsigned_integer());
  terr->add_option("--positions", t->config.positions, "Robot positions along the tunnels")
      ->capture_default_str()
      ->check(CLI::Range(1, 100000));
  terr->add_option("--repeats", t->config.repeats,
                   "Processes run this many times per position, the fastest kept")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  terr->add_option("--storages", t->storages,
                   "Comma-separated subset of grid,quadtree,cached_quadtree,tiled,tiled_quantised");
  terr->add_option("--markdown", t->markdown, "Also write the Markdown tables to this file");
  terr->callback([t] { run_terrain(*t); });

  add_bench_paper_command(*bench);
}

}  // namespace burrow::cli
