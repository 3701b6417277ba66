#pragma once

#include <cmath>

namespace burrow::map {

/// What a known cell holds: the fused terrain height (metres, map frame) and its variance (m^2).
/// Whether a cell is known is a property of the storage (a cell that was never measured has no
/// value at all), so this type has no "known" flag.
struct Cell {
  float height = 0.0f;
  float variance = 0.0f;

  friend bool operator==(const Cell&, const Cell&) = default;
};

/// One height measurement of a cell from one cloud: z_k and sigma_{z,k}^2.
struct HeightMeasurement {
  float height = 0.0f;
  float variance = 0.0f;
};

/// A measurement is usable when both numbers are finite and the variance is positive.
inline bool is_valid(const HeightMeasurement& m) {
  return std::isfinite(m.height) && std::isfinite(m.variance) && m.variance > 0.0f;
}

/// The first measurement of an unknown cell becomes its value.
inline Cell first_measurement(const HeightMeasurement& z) {
  return {z.height, z.variance};
}

/// One-dimensional Kalman update, equations (1) and (2) of the paper:
///   h_k       = (sigma_z^2 h_{k-1} + sigma_h^2 z_k) / (sigma_z^2 + sigma_h^2)
///   sigma_h^2 = (sigma_z^2 sigma_h^2) / (sigma_z^2 + sigma_h^2)
/// Evaluated in double and rounded once to float, so every storage gets the same bits.
inline Cell fuse(const Cell& prior, const HeightMeasurement& z) {
  const double vh = prior.variance;
  const double vz = z.variance;
  const double sum = vz + vh;
  const double h =
      (vz * static_cast<double>(prior.height) + vh * static_cast<double>(z.height)) / sum;
  const double v = (vz * vh) / sum;
  return {static_cast<float>(h), static_cast<float>(v)};
}

}  // namespace burrow::map
