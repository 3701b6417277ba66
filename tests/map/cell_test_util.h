#pragma once

// Helpers the storage tests share.

#include <bit>
#include <cmath>
#include <cstdint>
#include <optional>
#include <random>

#include "burrow/map/cell.h"

namespace burrow::map::test_util {

// Exact equality of the stored bits (operator== on floats would equate 0.0 and -0.0).
inline bool same_bits(const std::optional<Cell>& a, const std::optional<Cell>& b) {
  if (a.has_value() != b.has_value()) return false;
  if (!a) return true;
  return std::bit_cast<std::uint32_t>(a->height) == std::bit_cast<std::uint32_t>(b->height) &&
         std::bit_cast<std::uint32_t>(a->variance) == std::bit_cast<std::uint32_t>(b->variance);
}

// Height in [-5, 5] m, variance log-uniform in [e^-9, 1] m^2.
inline HeightMeasurement random_measurement(std::mt19937_64& rng) {
  std::uniform_real_distribution<float> height(-5.0f, 5.0f);
  std::uniform_real_distribution<float> log_var(-9.0f, 0.0f);
  return {height(rng), std::exp(log_var(rng))};
}

}  // namespace burrow::map::test_util
