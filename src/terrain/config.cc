#include "burrow/terrain/config.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace burrow::terrain {

namespace {

void require_non_negative(double value, const char* name) {
  if (!std::isfinite(value) || value < 0.0) {
    throw std::invalid_argument(std::string(name) + " must be a finite non-negative number, got " +
                                std::to_string(value));
  }
}

}  // namespace

void validate(const TerrainConfig& config) {
  if (!std::isfinite(config.resolution) || config.resolution <= 0.0) {
    throw std::invalid_argument("resolution must be a finite positive number of metres, got " +
                                std::to_string(config.resolution));
  }
  require_non_negative(config.g_max, "g_max");
  require_non_negative(config.robot_radius, "robot radius");
  require_non_negative(config.cost_weight, "cost weight");
  require_non_negative(config.influence_distance, "influence distance");
  require_non_negative(config.bridge_max_rise, "bridge max rise");
  if (config.robot_radius / config.resolution > 1e6) {
    throw std::invalid_argument("robot radius is more than a million cells");
  }
  if (config.cluster_max_size < 1) {
    throw std::invalid_argument("cluster max size must be at least 1, got " +
                                std::to_string(config.cluster_max_size));
  }
  if (config.frontier_min_cells < 1) {
    throw std::invalid_argument("frontier min cells must be at least 1, got " +
                                std::to_string(config.frontier_min_cells));
  }
  if (config.max_expansions < 0) {
    throw std::invalid_argument("max expansions must be >= 0 (0 = unlimited), got " +
                                std::to_string(config.max_expansions));
  }
  if (config.bridge_max_gap_cells < 0) {
    throw std::invalid_argument("bridge max gap must be >= 0 cells (0 = no bridging), got " +
                                std::to_string(config.bridge_max_gap_cells));
  }
}

}  // namespace burrow::terrain
