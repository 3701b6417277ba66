#pragma once

// Independent brute-force references for the terrain tests, written from the contract (issue 3)
// and reading the map cell by cell through find(), never through a view or the library's
// kernels.

#include <cmath>
#include <cstdint>
#include <limits>
#include <queue>
#include <random>
#include <vector>

#include "burrow/map/dense_grid.h"
#include "burrow/terrain/config.h"
#include "burrow/terrain/layers.h"

namespace burrow::terrain::testing {

using map::CellBox;
using map::CellIndex;

// A random elevation map: smooth-ish terrain with steps, a fraction of unknown cells, over a
// box that may start at negative indices. Cells just outside `box` are known too, so tests
// see whether the processes really ignore what lies outside their box.
struct RandomScene {
  map::DenseGrid grid;
  CellBox box;
};

inline RandomScene random_scene(std::mt19937_64& rng, int max_side = 24) {
  std::uniform_int_distribution<int> side(1, max_side), origin(-5, 5);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const int rows = side(rng), cols = side(rng);
  const CellIndex o{origin(rng), origin(rng)};
  const double unknown_p = u(rng) * 0.5;
  const double step_p = u(rng) * 0.3;
  RandomScene s{map::DenseGrid{map::MapGeometry(0.075)}, {o, {o.i + rows, o.j + cols}}};
  for (int i = o.i - 1; i <= o.i + rows; ++i) {
    for (int j = o.j - 1; j <= o.j + cols; ++j) {
      if (u(rng) < unknown_p) continue;
      // Heights on a 0.05 m lattice plus a little noise: g_max comparisons have near-ties.
      double h = 0.02 * i + 0.01 * j + 0.05 * std::floor(u(rng) * 3.0);
      if (u(rng) < step_p) h += 0.5;
      s.grid.set({i, j}, {static_cast<float>(h), 1e-4f});
    }
  }
  return s;
}

inline bool known_in_box(const map::DenseGrid& g, const CellBox& box, CellIndex c) {
  return box.contains(c) && g.is_known(c);
}

// Equation (3) literally.
inline std::vector<std::uint8_t> reference_traversable(const map::DenseGrid& g, const CellBox& box,
                                                       double g_max) {
  std::vector<std::uint8_t> out;
  for (int i = box.min.i; i < box.max.i; ++i) {
    for (int j = box.min.j; j < box.max.j; ++j) {
      if (!g.is_known({i, j})) {
        out.push_back(kUnknown);
        continue;
      }
      const double h = g.find({i, j})->height;
      double gh = 0.0;
      const CellIndex nbrs[4] = {{i - 1, j}, {i + 1, j}, {i, j - 1}, {i, j + 1}};
      for (const CellIndex n : nbrs) {
        if (known_in_box(g, box, n)) gh = std::max(gh, std::abs(h - double{g.find(n)->height}));
      }
      out.push_back(gh > g_max ? kUntraversable : kTraversable);
    }
  }
  return out;
}

// Squared distance (cells^2) from each cell to the nearest untraversable cell, by trying all
// pairs; -1 where there is none.
inline std::vector<std::int64_t> reference_squared_distance(const std::vector<std::uint8_t>& codes,
                                                            int rows, int cols) {
  std::vector<std::int64_t> out(codes.size(), -1);
  for (int i = 0; i < rows; ++i) {
    for (int j = 0; j < cols; ++j) {
      std::int64_t best = -1;
      for (int a = 0; a < rows; ++a) {
        for (int b = 0; b < cols; ++b) {
          if (codes[a * cols + b] != kUntraversable) continue;
          const std::int64_t d2 = std::int64_t{a - i} * (a - i) + std::int64_t{b - j} * (b - j);
          if (best < 0 || d2 < best) best = d2;
        }
      }
      out[i * cols + j] = best;
    }
  }
  return out;
}

// Growing by its definition: a known cell whose centre is within the radius of an
// untraversable cell centre (brute force over all pairs, distances in metres).
inline std::vector<std::uint8_t> reference_grown(const std::vector<std::uint8_t>& codes, int rows,
                                                 int cols, double r, double radius) {
  std::vector<std::uint8_t> out(codes);
  for (int i = 0; i < rows; ++i) {
    for (int j = 0; j < cols; ++j) {
      if (codes[i * cols + j] == kUnknown) continue;
      for (int a = 0; a < rows; ++a) {
        for (int b = 0; b < cols; ++b) {
          if (codes[a * cols + b] != kUntraversable) continue;
          if (std::hypot((a - i) * r, (b - j) * r) <= radius + 1e-9)
            out[i * cols + j] = kUntraversable;
        }
      }
    }
  }
  return out;
}

// Frontiers by direct scan: known, traversable after growing, an unknown 4-neighbour (outside
// the box counts as unknown).
inline std::vector<std::uint8_t> reference_frontiers(const map::DenseGrid& g, const CellBox& box,
                                                     const std::vector<std::uint8_t>& grown) {
  std::vector<std::uint8_t> out;
  std::size_t k = 0;
  for (int i = box.min.i; i < box.max.i; ++i) {
    for (int j = box.min.j; j < box.max.j; ++j, ++k) {
      bool f = false;
      if (g.is_known({i, j}) && grown[k] == kTraversable) {
        const CellIndex nbrs[4] = {{i - 1, j}, {i + 1, j}, {i, j - 1}, {i, j + 1}};
        for (const CellIndex n : nbrs) f = f || !known_in_box(g, box, n);
      }
      out.push_back(f ? 1 : 0);
    }
  }
  return out;
}

// Plain Dijkstra over the contract's graph (nodes: grown == traversable; 8 moves without
// corner cutting; step = length + cost of the target cell). Cost from `start` to every cell,
// +inf where unreachable.
inline std::vector<double> reference_dijkstra(const TerrainLayers& L, CellIndex start, double r) {
  const int rows = L.rows(), cols = L.cols();
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<double> dist(L.cells(), inf);
  auto node = [&](int i, int j) {
    return i >= 0 && i < rows && j >= 0 && j < cols && L.grown[i * cols + j] == kTraversable;
  };
  const int si = start.i - L.box.min.i, sj = start.j - L.box.min.j;
  if (!node(si, sj)) return dist;
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> q;
  dist[si * cols + sj] = 0.0;
  q.push({0.0, si * cols + sj});
  std::vector<bool> done(L.cells(), false);
  while (!q.empty()) {
    const auto [d, k] = q.top();
    q.pop();
    if (done[k]) continue;
    done[k] = true;
    const int i = k / cols, j = k % cols;
    for (int di = -1; di <= 1; ++di) {
      for (int dj = -1; dj <= 1; ++dj) {
        if (di == 0 && dj == 0) continue;
        if (!node(i + di, j + dj)) continue;
        if (di != 0 && dj != 0 && (!node(i + di, j) || !node(i, j + dj))) continue;
        const int n = (i + di) * cols + (j + dj);
        const double nd = d + ((di != 0 && dj != 0) ? r * std::sqrt(2.0) : r) + L.cost[n];
        if (nd < dist[n]) {
          dist[n] = nd;
          q.push({nd, n});
        }
      }
    }
  }
  return dist;
}

}  // namespace burrow::terrain::testing
