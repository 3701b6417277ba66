#pragma once

// A grouped bar chart drawn into an RgbImage, without text (there is no font): groups along x,
// one bar per series in each group, a legend of coloured squares at the top left in series
// order. The labels go next to the picture (results.md names groups, series and colours).

#include <string>
#include <vector>

#include "burrow/io/png_image.h"

namespace burrow::bench {

struct BarSeries {
  std::string name;
  io::Rgb colour;
  std::vector<double> values;  // one per group; <= 0 or missing: no bar
};

struct BarChartOptions {
  int width = 960;
  int height = 480;
  // Log scale: bars from `log_floor` up, grid lines at every power of ten. Linear: from 0, grid
  // lines at a round step (1, 2 or 5 times a power of ten, 4-10 lines).
  bool log_scale = false;
  double log_floor = 0.01;
};

// Throws std::invalid_argument when there is no group or no series.
io::RgbImage draw_bar_chart(std::size_t groups, const std::vector<BarSeries>& series,
                            const BarChartOptions& options = {});

// The grid-line step draw_bar_chart uses for a linear axis up to `max_value` (> 0).
double linear_tick_step(double max_value);

}  // namespace burrow::bench
