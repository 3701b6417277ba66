#pragma once

#include <bit>
#include <cstdint>

#include "burrow/map/storage.h"

namespace burrow::map {

/// 64-bit mixing (splitmix64 finaliser).
constexpr std::uint64_t mix64(std::uint64_t x) {
  x ^= x >> 30;
  x *= 0xbf58476d1ce4e5b9ULL;
  x ^= x >> 27;
  x *= 0x94d049bb133111ebULL;
  x ^= x >> 31;
  return x;
}

inline std::uint64_t cell_hash(CellIndex c, const Cell& v) {
  const std::uint64_t key = (static_cast<std::uint64_t>(static_cast<std::uint32_t>(c.i)) << 32) |
                            static_cast<std::uint32_t>(c.j);
  const std::uint64_t val =
      (static_cast<std::uint64_t>(std::bit_cast<std::uint32_t>(v.height)) << 32) |
      std::bit_cast<std::uint32_t>(v.variance);
  return mix64(mix64(key) ^ (val + 0x9e3779b97f4a7c15ULL));
}

/// Order-independent digest of a map's content (every known cell, its index and the exact bits
/// of its height and variance), so storages that iterate in different orders can be compared.
template <class Storage>
std::uint64_t content_checksum(const Storage& s) {
  std::uint64_t sum = 0;
  std::uint64_t count = 0;
  s.for_each_known([&](CellIndex c, const Cell& v) {
    sum += cell_hash(c, v);
    ++count;
  });
  return mix64(sum ^ mix64(count));
}

}  // namespace burrow::map
