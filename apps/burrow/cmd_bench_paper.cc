// `burrow bench paper`: the paper's Tables 1-3 on this machine (see bench/paper_benchmark.h).
#include <iostream>
#include <memory>
#include <sstream>

#include "commands.h"
#include "paper_benchmark.h"

namespace burrow::cli {
namespace {

struct PaperOptions {
  bench::PaperBenchConfig config;
  bool quick = false;
  std::string out;
  std::string mesh_dir;
  std::string memory_worlds = "entrance,network";
  CLI::Option* memory_worlds_option = nullptr;
};

void run_paper(PaperOptions& o) {
  auto& c = o.config;
  c.memory_worlds.clear();
  std::stringstream in(o.memory_worlds);
  for (std::string w; std::getline(in, w, ',');) {
    if (!w.empty()) c.memory_worlds.push_back(w);
  }
  if (o.quick) {
    // For CI: a few metres of the same mission, and only the mine entrance for memory.
    c.max_clouds = 40;
    if (o.memory_worlds_option->count() == 0) c.memory_worlds = {"entrance"};
    o.mesh_dir.clear();
  }
  c.mesh_dir = o.mesh_dir;
  const auto report = bench::run_paper_benchmark(
      c, o.out, [](const std::string& what) { std::cerr << "bench paper: " << what << std::endl; });
  bench::write_paper_outputs(report, o.out);
  std::cout << "wrote " << o.out << "/results.md, table1.csv, table2.csv, table3.csv, "
            << "checksums.csv, recording.csv, table1.png, table3.png" << std::endl;
}

}  // namespace

void add_bench_paper_command(CLI::App& bench) {
  auto o = std::make_shared<PaperOptions>();
  auto* paper = bench.add_subcommand(
      "paper",
      "The paper's Tables 1-3 (a recorded hexapod mission replayed through every storage, CPU, "
      "memory per world) beside the dense grid and OctoMap");
  paper->add_option("--out", o->out, "Folder for the tables, results.md and the plots")->required();
  paper->add_flag(
      "--quick", o->quick,
      "A short replay (the first 40 clouds), no meshes, and by default the entrance world only");
  paper->add_option("--path-m", o->config.path_m, "Length of the recorded path, metres")
      ->capture_default_str()
      ->check(finite_number() & CLI::Range(0.1, 1000.0));
  paper->add_option("--camera-columns", o->config.camera_columns, "RGB-D depth image width")
      ->capture_default_str()
      ->check(CLI::Range(8, 4096));
  paper->add_option("--camera-rows", o->config.camera_rows, "RGB-D depth image height")
      ->capture_default_str()
      ->check(CLI::Range(8, 4096));
  paper->add_option("--seed", o->config.seed, "Mission and world seed")
      ->capture_default_str()
      ->check(unsigned_integer());
  o->memory_worlds_option =
      paper
          ->add_option("--memory-worlds", o->memory_worlds,
                       "Comma-separated built-in worlds for Table 3 (--quick: entrance)")
          ->capture_default_str();
  paper->add_option("--mesh-dir", o->mesh_dir,
                    "Folder of mine meshes (.dae, .obj, .stl, .ply) also measured in Table 3");
  paper->callback([o] { run_paper(*o); });
}

}  // namespace burrow::cli
