#pragma once

#include <cmath>

namespace burrow::map3d {

/// log(p / (1 - p)), computed in double and rounded to float, exactly as OctoMap's
/// octomap::logodds() does, so parameters set from the same probabilities are the same floats
/// (OccupancyParams.DefaultsAreOctoMapsDefaults).
inline float logodds(double probability) {
  return static_cast<float>(std::log(probability / (1.0 - probability)));
}

/// OctoMap's sensor model, so that maps built by burrow and by octomap::OcTree compare voxel for
/// voxel. The defaults are OctoMap's (AbstractOccupancyOcTree's constructor): hit 0.7, miss 0.4,
/// clamping 0.1192 .. 0.971, occupancy threshold 0.5.
struct OccupancyParams {
  double resolution = 0.1;  ///< voxel edge, metres
  /// Longest ray that marks its end voxel occupied, metres; a longer one marks only the free part
  /// up to max_range (OctoMap's maxrange). Negative: unlimited.
  double max_range = -1.0;
  float hit = logodds(0.7);                 ///< 0.8473: added to a voxel a point ends in
  float miss = logodds(0.4);                ///< -0.4055: added to a voxel a ray passes
  float clamp_min = logodds(0.1192);        ///< -2.0
  float clamp_max = logodds(0.971);         ///< 3.5110 (OctoMap's comment rounds it to 3.5)
  float occupied_threshold = logodds(0.5);  ///< 0: log-odds at or above it are occupied

  /// OctoMap's isNodeOccupied: at or above the threshold.
  bool is_occupied(float log_odds) const { return log_odds >= occupied_threshold; }
};

/// One measurement applied to a voxel's log-odds, as OctoMap's updateNodeLogOdds does it: the sum
/// in float, then clamped. An unknown voxel (NaN) starts from 0, the value of a new OcTreeNode.
inline float updated_log_odds(float current, float delta, const OccupancyParams& p) {
  float v = std::isnan(current) ? 0.0f : current;
  v += delta;
  if (v < p.clamp_min) v = p.clamp_min;
  if (v > p.clamp_max) v = p.clamp_max;
  return v;
}

}  // namespace burrow::map3d
