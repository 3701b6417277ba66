#pragma once

#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>

#include "burrow/sim/builtin_worlds.h"
#include "burrow/sim/mesh_loader.h"

namespace burrow::cli {

// Thrown for anything the user got wrong (bad file, bad value): the CLI prints the message and
// exits with code 2, like a usage error.
struct UserError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Every floating-point option checks this first: CLI::Range, CLI::PositiveNumber and
// CLI::NonNegativeNumber let NaN through (every comparison with it is false), and the last two
// let infinity through.
inline CLI::Validator finite_number() {
  return CLI::Validator(
      [](std::string& in) {
        double v = 0.0;
        if (!CLI::detail::lexical_cast(in, v) || !std::isfinite(v)) {
          return "not a finite number: " + in;
        }
        return std::string();
      },
      "NUMBER");
}

// For unsigned options: CLI11 converts "-1" to an unsigned by wrapping round.
inline CLI::Validator unsigned_integer() {
  return CLI::Validator(
      [](std::string& in) {
        unsigned long long v = 0;
        if (in.empty() || in.find_first_not_of("0123456789") != std::string::npos ||
            !CLI::detail::lexical_cast(in, v)) {
          return "not a non-negative integer: " + in;
        }
        return std::string();
      },
      "UINT");
}

// `--fusion-conflict-sigmas` (map::FusionConfig::conflict_sigmas), shared by `explore` and `map`.
inline CLI::Option* add_fusion_conflict_option(CLI::App* cmd, double& sigmas) {
  return cmd
      ->add_option("--fusion-conflict-sigmas", sigmas,
                   "A measurement this many sigmas off a cell's height, with the cell the more "
                   "certain, resets the cell's variance to the measurement's before fusing (0: "
                   "the paper's update alone)")
      ->capture_default_str()
      ->check(finite_number() & CLI::Range(0.0, 1e6));
}

// `--drift-seed` and `--drift-scale` (mission::MissionConfig::drift_seed, drift_scale), shared by
// `explore` and `soak`.
inline void add_drift_options(CLI::App* cmd, std::optional<std::uint64_t>& seed, double& scale) {
  cmd->add_option("--drift-seed", seed,
                  "Seed of the localization drift alone (default: --seed): the same world and "
                  "sensor noise with another drift")
      ->check(unsigned_integer());
  cmd->add_option("--drift-scale", scale,
                  "Factor on the robot's localization drift (0: none; 2: twice the random walks "
                  "and heading scale error)")
      ->capture_default_str()
      ->check(finite_number() & CLI::Range(0.0, 1e3));
}

// The built-in worlds' names, comma separated, for an option's help.
inline std::string builtin_worlds_text() {
  std::string worlds;
  for (const auto& n : sim::builtin_world_names()) worlds += (worlds.empty() ? "" : ", ") + n;
  return worlds;
}

// `--up` of a mesh world (`explore`, `bound`): auto or an axis.
inline sim::UpAxis mesh_up_axis(const std::string& text) {
  const auto up = sim::parse_up_axis(text);
  if (!up) throw UserError("--up must be auto, +x, -x, +y, -y, +z or -z, got '" + text + "'");
  return *up;
}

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
void add_bound_command(CLI::App& app);

}  // namespace burrow::cli
