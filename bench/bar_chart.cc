#include "bar_chart.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace burrow::bench {
namespace {

void fill_rect(io::RgbImage& img, int x0, int y0, int x1, int y1, io::Rgb c) {
  for (int y = std::max(0, y0); y < std::min(img.height(), y1); ++y) {
    for (int x = std::max(0, x0); x < std::min(img.width(), x1); ++x) img.put(x, y, c);
  }
}

}  // namespace

double linear_tick_step(double max_value) {
  const double raw = max_value / 5.0;
  const double decade = std::pow(10.0, std::floor(std::log10(raw)));
  for (const double m : {1.0, 2.0, 5.0}) {
    if (m * decade >= raw) return m * decade;
  }
  return 10.0 * decade;
}

io::RgbImage draw_bar_chart(std::size_t groups, const std::vector<BarSeries>& series,
                            const BarChartOptions& o) {
  if (groups == 0 || series.empty()) {
    throw std::invalid_argument("draw_bar_chart: no groups or no series");
  }
  io::RgbImage img(o.width, o.height, {255, 255, 255});
  const int left = 40, right = 20, top = 40, bottom = 30;
  const int plot_w = o.width - left - right;
  const int plot_h = o.height - top - bottom;
  double vmax = 0.0;
  for (const auto& s : series) {
    for (const double v : s.values) {
      if (std::isfinite(v)) vmax = std::max(vmax, v);
    }
  }
  if (!(vmax > 0.0)) vmax = 1.0;
  // Value -> fraction of the plot height.
  double lo = 0.0, hi = vmax;
  if (o.log_scale) {
    lo = std::floor(std::log10(o.log_floor));
    hi = std::max(lo + 1.0, std::ceil(std::log10(vmax)));
  } else {
    const double step = linear_tick_step(vmax);
    hi = std::ceil(vmax / step) * step;
  }
  auto y_of = [&](double v) {
    double f = 0.0;
    if (o.log_scale) {
      f = v > 0.0 ? (std::log10(std::max(v, o.log_floor)) - lo) / (hi - lo) : 0.0;
    } else {
      f = v / hi;
    }
    return top + plot_h - static_cast<int>(std::lround(std::clamp(f, 0.0, 1.0) * plot_h));
  };
  const io::Rgb grid_line{220, 220, 220};
  if (o.log_scale) {
    for (double e = lo; e <= hi + 1e-9; e += 1.0) {
      const int y = y_of(std::pow(10.0, e));
      img.draw_line(left, y, left + plot_w, y, grid_line);
    }
  } else {
    const double step = linear_tick_step(vmax);
    for (double v = step; v <= hi + 1e-9 * hi; v += step) {
      const int y = y_of(v);
      img.draw_line(left, y, left + plot_w, y, grid_line);
    }
  }
  const int group_w = plot_w / static_cast<int>(groups);
  const int bar_w = std::max(1, (group_w * 4 / 5) / static_cast<int>(series.size()));
  for (std::size_t g = 0; g < groups; ++g) {
    const int gx = left + static_cast<int>(g) * group_w + group_w / 10;
    for (std::size_t s = 0; s < series.size(); ++s) {
      if (g >= series[s].values.size()) continue;
      const double v = series[s].values[g];
      if (!(v > 0.0) || !std::isfinite(v)) continue;
      const int x = gx + static_cast<int>(s) * bar_w;
      fill_rect(img, x, y_of(v), x + bar_w - 1, top + plot_h, series[s].colour);
    }
    // A tick between groups.
    const int tx = left + static_cast<int>(g + 1) * group_w;
    img.draw_line(tx, top + plot_h, tx, top + plot_h + 6, {0, 0, 0});
  }
  const io::Rgb axis{0, 0, 0};
  img.draw_line(left, top, left, top + plot_h, axis);
  img.draw_line(left, top + plot_h, left + plot_w, top + plot_h, axis);
  // Legend: a square per series, in order.
  for (std::size_t s = 0; s < series.size(); ++s) {
    const int x = left + 10 + static_cast<int>(s) * 24;
    fill_rect(img, x, 12, x + 16, 28, series[s].colour);
  }
  return img;
}

}  // namespace burrow::bench
