#pragma once

// How one cloud's measurements are fused into a map: the paper's Kalman update (cell.h), and
// optionally a rule for measurements that contradict what the map holds.
//
// Why the rule: the plain update weighs a measurement against everything fused before it. A
// cell seen from afar a few hundred times (each far measurement noisy, but together a small
// variance) ends up with a variance so small that the near, accurate measurements that follow
// hardly move it: the variance of the prior is the only thing the update listens to, and it no
// longer says how wrong the height may be. On the mine meshes a passage's floor, seen first at
// grazing angles over a ledge, stayed 0.1-1.2 m above the truth after the robot stood next to
// it, and the passage was closed to planning for good. elevation_mapping meets the same problem
// with a Mahalanobis test and a multi-height variance; here the test is kept, and a prior that
// fails it is given the measurement's variance before the update, so that contradicting
// measurements move the cell halfway each time instead of being outweighed.

#include <cmath>
#include <cstddef>
#include <span>
#include <stdexcept>
#include <string>

#include "burrow/map/cell.h"
#include "burrow/map/fusion_defaults.h"
#include "burrow/map/storage.h"

namespace burrow::map {

struct FusionConfig {
  /// A measurement whose height differs from the known cell's by more than this many standard
  /// deviations of the difference, sqrt(sigma_h^2 + sigma_z^2), while the cell's variance is the
  /// smaller of the two, is a conflict: the cell's variance is raised to the measurement's
  /// before the update. 0 turns the rule off (the paper's update alone, as `bench paper`
  /// replays it).
  double conflict_sigmas = kDefaultConflictSigmas;
};

/// Throws std::invalid_argument naming the field when it is negative or not finite.
inline void validate(const FusionConfig& f) {
  if (!(std::isfinite(f.conflict_sigmas) && f.conflict_sigmas >= 0.0)) {
    throw std::invalid_argument("fusion.conflict_sigmas must be a finite number >= 0, got " +
                                std::to_string(f.conflict_sigmas));
  }
}

/// Whether `z` conflicts with the known cell `prior` under `k` sigmas (k > 0), evaluated in
/// double so that every storage decides alike.
inline bool is_conflict(const Cell& prior, const HeightMeasurement& z, double k) {
  const double vh = prior.variance;
  const double vz = z.variance;
  const double d = std::abs(static_cast<double>(prior.height) - static_cast<double>(z.height));
  return k > 0.0 && vh < vz && d > k * std::sqrt(vh + vz);
}

/// What a conflict makes of the cell before the update: its height with the measurement's
/// variance (the update then lands halfway between the two heights).
inline Cell conflict_reset(const Cell& prior, const HeightMeasurement& z) {
  return {prior.height, z.variance};
}

/// The prior the update starts from: `prior` itself, or conflict_reset() for a conflict.
inline Cell conflict_prior(const Cell& prior, const HeightMeasurement& z, double k) {
  return is_conflict(prior, z, k) ? conflict_reset(prior, z) : prior;
}

/// Fuses one cloud's measurements (one per cell, as sensor::HeightMeasurementBuilder makes them)
/// into `storage` under `config`; returns how many were conflicts. Every prior is judged against
/// the map as it was before the cloud, then the batch is fused as storage.fuse_all() fuses it.
template <ElevationStorage S>
std::size_t fuse_cloud(S& storage, std::span<const CellMeasurement> batch,
                       const FusionConfig& config) {
  std::size_t conflicts = 0;
  if (config.conflict_sigmas > 0.0) {
    for (const CellMeasurement& m : batch) {
      const std::optional<Cell> prior = storage.find(m.index);
      if (prior && is_conflict(*prior, m.measurement, config.conflict_sigmas)) {
        storage.set(m.index, conflict_reset(*prior, m.measurement));
        ++conflicts;
      }
    }
  }
  storage.fuse_all(batch);
  return conflicts;
}

}  // namespace burrow::map
