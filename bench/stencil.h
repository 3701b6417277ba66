#pragma once

// The window stencil of the access benchmark: the 4-neighbour maximum height difference (the
// paper's equation (3)) over the interior of a view's box, read with rolling row buffers.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "burrow/map/checksum.h"
#include "burrow/map/storage.h"

namespace burrow::bench {

struct StencilBuffers {
  std::vector<float> h[3];
  std::vector<std::uint8_t> known[3];
};

// Returns an order-independent digest of the result so storages can be compared; `cells` gets
// the number of cells evaluated.
template <map::MapView View>
std::uint64_t max_height_difference(const View& view, StencilBuffers& buf, std::int64_t& cells) {
  const map::CellBox box = view.box();
  cells = 0;
  if (box.rows() < 3 || box.cols() < 3) return 0;
  const auto n = static_cast<std::int32_t>(box.cols());
  for (int k = 0; k < 3; ++k) {
    buf.h[k].resize(n);
    buf.known[k].resize(n);
  }
  int prev = 0, cur = 1, next = 2;
  view.read_row(box.min.i, box.min.j, n, buf.h[prev].data(), buf.known[prev].data());
  view.read_row(box.min.i + 1, box.min.j, n, buf.h[cur].data(), buf.known[cur].data());
  std::uint64_t digest = 0;
  for (std::int32_t i = box.min.i + 1; i + 1 < box.max.i; ++i) {
    view.read_row(i + 1, box.min.j, n, buf.h[next].data(), buf.known[next].data());
    const float* hp = buf.h[prev].data();
    const float* hc = buf.h[cur].data();
    const float* hn = buf.h[next].data();
    const std::uint8_t* kp = buf.known[prev].data();
    const std::uint8_t* kc = buf.known[cur].data();
    const std::uint8_t* kn = buf.known[next].data();
    std::uint64_t row_sum = 0;
    for (std::int32_t c = 1; c + 1 < n; ++c) {
      if (!kc[c]) continue;
      const float h = hc[c];
      float g = 0.0f;
      if (kp[c]) g = std::max(g, std::fabs(h - hp[c]));
      if (kn[c]) g = std::max(g, std::fabs(h - hn[c]));
      if (kc[c - 1]) g = std::max(g, std::fabs(h - hc[c - 1]));
      if (kc[c + 1]) g = std::max(g, std::fabs(h - hc[c + 1]));
      row_sum += static_cast<std::uint64_t>(std::bit_cast<std::uint32_t>(g)) * (c + 1);
    }
    digest += map::mix64(row_sum + static_cast<std::uint64_t>(static_cast<std::uint32_t>(i)));
    cells += n - 2;
    const int t = prev;
    prev = cur;
    cur = next;
    next = t;
  }
  return digest;
}

}  // namespace burrow::bench
