#include "burrow/io/map_export.h"

#include <stdexcept>
#include <string>

#include "burrow/io/npy.h"

namespace burrow::io {

MapLayers make_unknown_layers(const map::CellBox& box, double resolution) {
  constexpr std::int64_t kMaxCells = std::int64_t{1} << 31;
  MapLayers out;
  out.box = box;
  out.resolution = resolution;
  if (box.empty()) return out;
  if (box.cells() > kMaxCells) {
    throw std::length_error("map export: box of " + std::to_string(box.rows()) + " x " +
                            std::to_string(box.cols()) + " cells is too large to export densely");
  }
  out.rows = static_cast<std::size_t>(box.rows());
  out.cols = static_cast<std::size_t>(box.cols());
  const std::size_t n = out.rows * out.cols;
  out.height.assign(n, std::numeric_limits<float>::quiet_NaN());
  out.variance.assign(n, std::numeric_limits<float>::quiet_NaN());
  return out;
}

void write_layers_npy(const MapLayers& layers, const std::filesystem::path& height_path,
                      const std::filesystem::path& variance_path) {
  write_npy(height_path, layers.height.data(), layers.rows, layers.cols);
  write_npy(variance_path, layers.variance.data(), layers.rows, layers.cols);
}

}  // namespace burrow::io
