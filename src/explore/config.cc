#include "burrow/explore/config.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace burrow::explore {

namespace {

void require(bool ok, const char* field, double value, const char* what) {
  if (!ok) {
    throw std::invalid_argument(std::string("ExplorerConfig: ") + field + " must be " + what +
                                ", got " + std::to_string(value));
  }
}

bool positive(double v) {
  return std::isfinite(v) && v > 0.0;
}
bool non_negative(double v) {
  return std::isfinite(v) && v >= 0.0;
}

}  // namespace

std::string_view strategy_name(Strategy s) {
  switch (s) {
    case Strategy::kPaper:
      return "paper";
    case Strategy::kNearest:
      return "nearest";
    case Strategy::kTour:
      return "tour";
  }
  throw std::invalid_argument("strategy_name: not a Strategy (" +
                              std::to_string(static_cast<int>(s)) + ")");
}

std::optional<Strategy> parse_strategy(std::string_view name) {
  for (const Strategy s : {Strategy::kPaper, Strategy::kNearest, Strategy::kTour}) {
    if (strategy_name(s) == name) return s;
  }
  return std::nullopt;
}

mapping::MapperConfig mapper_config(const ExplorerConfig& c) {
  mapping::MapperConfig m;
  m.resolution_m = c.terrain.resolution;
  m.window = c.window;
  m.noise = c.noise;
  m.surface_filter = c.surface_filter;
  m.fusion = c.fusion;
  m.pose_guard = c.pose_guard;
  m.timing_clock = c.timing_clock;
  return m;
}

void validate(const ExplorerConfig& c) {
  (void)strategy_name(c.strategy);  // throws for a value outside the enum
  if (c.strategy != Strategy::kPaper && !c.memory.enabled) {
    throw std::invalid_argument(
        "ExplorerConfig: the nearest and tour strategies need the global memory (memory.enabled)");
  }
  require(non_negative(c.nearest.potential_scale), "nearest.potential_scale",
          c.nearest.potential_scale, "finite and >= 0");
  require(non_negative(c.nearest.gain_scale), "nearest.gain_scale", c.nearest.gain_scale,
          "finite and >= 0");
  require(positive(c.nearest.progress_timeout_s), "nearest.progress_timeout_s",
          c.nearest.progress_timeout_s, "finite and positive");
  require(non_negative(c.nearest.progress_min_m), "nearest.progress_min_m",
          c.nearest.progress_min_m, "finite and >= 0");
  require(positive(c.tour.progress_timeout_s), "tour.progress_timeout_s", c.tour.progress_timeout_s,
          "finite and positive");
  require(non_negative(c.tour.progress_min_m), "tour.progress_min_m", c.tour.progress_min_m,
          "finite and >= 0");
  require(c.tour.max_stops >= 1, "tour.max_stops", c.tour.max_stops, "at least 1");
  require(non_negative(c.tour.min_range_m), "tour.min_range_m", c.tour.min_range_m,
          "finite and >= 0");
  require(std::isfinite(c.tour.max_range_m) && c.tour.max_range_m >= c.tour.min_range_m,
          "tour.max_range_m", c.tour.max_range_m, "finite and >= tour.min_range_m");
  require(positive(c.tour.field_of_view_rad), "tour.field_of_view_rad", c.tour.field_of_view_rad,
          "finite and positive");
  require(non_negative(c.tour.look_spacing_m), "tour.look_spacing_m", c.tour.look_spacing_m,
          "finite and >= 0");
  require(c.tour.close_after_looks >= 0, "tour.close_after_looks", c.tour.close_after_looks,
          ">= 0");
  terrain::validate(c.terrain);
  control::validate(c.follower);
  // The mapping half (fusion, noise, surface filter, pose guard, window) as the mapper checks it.
  mapping::validate(mapper_config(c));
  require(positive(c.exploration_period_s), "exploration_period_s", c.exploration_period_s,
          "finite and positive");
  require(non_negative(c.start_search_radius_m), "start_search_radius_m", c.start_search_radius_m,
          "finite and >= 0");
  require(non_negative(c.start_max_slope), "start_max_slope", c.start_max_slope, "finite and >= 0");
  require(c.max_goal_visits >= 1, "max_goal_visits", c.max_goal_visits, ">= 1");
  require(non_negative(c.goal_visit_radius_m), "goal_visit_radius_m", c.goal_visit_radius_m,
          "finite and >= 0");
  require(non_negative(c.corner_cut_m), "corner_cut_m", c.corner_cut_m, "finite and >= 0");
  require(non_negative(c.early_decision_m), "early_decision_m", c.early_decision_m,
          "finite and >= 0");
  require(c.corner_rounds >= 0 && c.corner_rounds <= 6, "corner_rounds", c.corner_rounds,
          "in [0, 6]");
  require(non_negative(c.path_simplify_tolerance_m), "path_simplify_tolerance_m",
          c.path_simplify_tolerance_m, "finite and >= 0");
  require(positive(c.approach_radius_m), "approach_radius_m", c.approach_radius_m,
          "finite and positive");
  require(non_negative(c.approach_wide_radius_m), "approach_wide_radius_m",
          c.approach_wide_radius_m, "finite and >= 0");
  require(positive(c.approach_min_gain_m), "approach_min_gain_m", c.approach_min_gain_m,
          "finite and positive");
  require(non_negative(c.blocked_mark_radius_m), "blocked_mark_radius_m", c.blocked_mark_radius_m,
          "finite and >= 0");
  require(non_negative(c.blocked_backup_m), "blocked_backup_m", c.blocked_backup_m,
          "finite and >= 0");
  require(positive(c.blocked_backup_speed_mps), "blocked_backup_speed_mps",
          c.blocked_backup_speed_mps, "finite and positive");
  const GlobalMemoryConfig& m = c.memory;
  require(positive(m.route_node_spacing_m), "memory.route_node_spacing_m", m.route_node_spacing_m,
          "finite and positive");
  require(non_negative(m.route_link_radius_m), "memory.route_link_radius_m", m.route_link_radius_m,
          "finite and >= 0");
  require(non_negative(m.route_min_node_separation_m) &&
              m.route_min_node_separation_m <= m.route_node_spacing_m,
          "memory.route_min_node_separation_m", m.route_min_node_separation_m,
          "finite, >= 0 and at most memory.route_node_spacing_m");
  require(non_negative(m.node_snap_radius_m), "memory.node_snap_radius_m", m.node_snap_radius_m,
          "finite and >= 0");
  require(non_negative(m.frontier_merge_distance_m), "memory.frontier_merge_distance_m",
          m.frontier_merge_distance_m, "finite and >= 0");
  require(non_negative(m.unreachable_radius_m), "memory.unreachable_radius_m",
          m.unreachable_radius_m, "finite and >= 0");
  require(non_negative(m.cut_link_penalty_m), "memory.cut_link_penalty_m", m.cut_link_penalty_m,
          "finite and >= 0");
  require(m.max_link_cuts >= 1, "memory.max_link_cuts", m.max_link_cuts, ">= 1");
  require(m.given_up_retries >= 0, "memory.given_up_retries", m.given_up_retries, ">= 0");
  require(m.travel_min_cells >= 1, "memory.travel_min_cells", m.travel_min_cells, ">= 1");
}

}  // namespace burrow::explore
