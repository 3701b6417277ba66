#pragma once

// Hillshaded colour pictures of elevation maps (from map_export's MapLayers).
//
// Picture convention: the map's x axis (cell index i) points right and its y axis (j) points up,
// as in a plot of the map frame seen from above. Picture column x = i - box.min.i, picture row
// y = (box.max.j - 1) - j (row 0, the top, is the largest j). So the picture is box.rows() cells
// wide and box.cols() cells high, and "north" (+y) is up.

#include <optional>

#include "burrow/io/map_export.h"
#include "burrow/io/png_image.h"

namespace burrow::io {

struct RenderOptions {
  /// Magnification: each (down-sampled) cell becomes a square of this many pixels a side.
  int pixels_per_cell = 1;
  /// Down-sampling: each pixel block stands for this many cells a side (their mean known height;
  /// unknown when none is known). See cells_per_pixel_to_fit().
  int cells_per_pixel = 1;
  /// Sun direction: azimuth clockwise from +y (up on the picture), altitude above the horizon.
  double sun_azimuth_deg = 315.0;
  double sun_altitude_deg = 45.0;
  /// Share of the colour a cell keeps in full shadow; the rest scales with the illumination.
  double ambient = 0.35;
  /// Exaggerates slopes for the shading (1 = true slopes).
  double z_factor = 1.0;
  /// Heights mapped to the two ends of the colour ramp; by default the range of the known cells.
  std::optional<double> min_height;
  std::optional<double> max_height;
  Rgb unknown{128, 128, 128};
};

/// The smallest down-sampling factor that makes a rows x cols map at most `max_pixels` on its
/// longer side (e.g. 13 334 cells = 1 km at 7.5 cm -> 4 for 4096 px).
int cells_per_pixel_to_fit(std::size_t rows, std::size_t cols, int max_pixels);

/// Colour ramp (viridis-like: dark blue, through teal and green, to yellow; perceptually
/// ordered and readable by most colour-blind viewers) at t in [0, 1], clamped.
Rgb height_colour(double t);

/// The picture, ceil(rows / cells_per_pixel) * pixels_per_cell wide and
/// ceil(cols / cells_per_pixel) * pixels_per_cell high. Cells with a non-finite height are
/// unknown. Throws std::invalid_argument for factors < 1, and std::length_error for a picture
/// of more than 2^28 pixels.
RgbImage render_hillshade(const MapLayers& layers, const RenderOptions& options = {});

}  // namespace burrow::io
