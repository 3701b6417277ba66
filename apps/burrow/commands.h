#pragma once

#include <CLI/CLI.hpp>
#include <stdexcept>
#include <string>

namespace burrow::cli {

// Thrown for anything the user got wrong (bad file, bad value): the CLI prints the message and
// exits with code 2, like a usage error.
struct UserError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Each subcommand lives in its own file and registers itself on the root app. The callback it
// sets does the work; errors propagate as exceptions.
void add_bench_command(CLI::App& app);
void add_bench_paper_command(CLI::App& bench);  // under `bench`
void add_explore_command(CLI::App& app);
void add_soak_command(CLI::App& app);
void add_costmap_command(CLI::App& app);
void add_plan_command(CLI::App& app);
void add_map_command(CLI::App& app);
void add_info_command(CLI::App& app);
void add_export_command(CLI::App& app);

}  // namespace burrow::cli
