// `burrow export FILE --npy OUT.npy / --png OUT.png [--region X0 Y0 X1 Y1]`: a saved map's cells
// as arrays or a picture.
#include <cmath>
#include <cstdio>
#include <memory>
#include <stdexcept>

#include "burrow/io/map_export.h"
#include "burrow/io/map_render.h"
#include "burrow/io/png_image.h"
#include "commands.h"
#include "saved_map.h"

namespace burrow::cli {
namespace {

struct ExportOptions {
  std::string file;
  std::string npy;
  std::string png;
  std::vector<double> region;  // x0 y0 x1 y1, metres
};

// The cells a region in metres covers: from the cell holding (x0, y0) to the one holding
// (x1, y1), inclusive.
map::CellBox region_box(const std::vector<double>& r, double resolution) {
  if (r.size() != 4) throw UserError("--region takes four numbers: X0 Y0 X1 Y1 (metres)");
  for (double v : r) {
    if (!std::isfinite(v)) throw UserError("--region values must be finite");
  }
  if (!(r[0] < r[2]) || !(r[1] < r[3])) {
    throw UserError("--region X0 Y0 X1 Y1 needs X0 < X1 and Y0 < Y1");
  }
  const map::MapGeometry g(resolution);
  const auto lo = g.try_index_of(r[0], r[1]);
  const auto hi = g.try_index_of(r[2], r[3]);
  if (!lo || !hi || hi->i == INT32_MAX || hi->j == INT32_MAX) {
    throw UserError("--region is outside the addressable map");
  }
  return {*lo, {hi->i + 1, hi->j + 1}};
}

// "out/x.npy" -> "out/x_variance.npy".
std::filesystem::path variance_path(const std::filesystem::path& npy) {
  return npy.parent_path() / (npy.stem().string() + "_variance" + npy.extension().string());
}

void run_export(const ExportOptions& o) {
  if (o.npy.empty() && o.png.empty()) throw UserError("give --npy OUT.npy and/or --png OUT.png");
  const SavedMap m = load_saved_map(o.file);
  const map::CellBox box = o.region.empty() ? m.tree.known_bounds().value_or(map::CellBox{})
                                            : region_box(o.region, m.info.resolution);
  io::MapLayers layers;
  try {
    layers = io::extract_layers(m.tree, box);
  } catch (const std::length_error& e) {
    throw UserError("--region is too large to export densely: " + std::string(e.what()));
  }
  if (!o.npy.empty()) {
    io::write_layers_npy(layers, o.npy, variance_path(o.npy));
    // Element [r][c] is cell (min i + r, min j + c): the arrays do not hold their origin.
    std::printf("export: cells i [%d, %d) j [%d, %d), %zu x %zu (%zu known) -> %s, %s\n", box.min.i,
                box.max.i, box.min.j, box.max.j, layers.rows, layers.cols, layers.known,
                o.npy.c_str(), variance_path(o.npy).c_str());
  }
  if (!o.png.empty()) {
    if (layers.rows == 0 || layers.cols == 0) throw UserError("nothing to draw: the map is empty");
    io::RenderOptions ro;
    ro.cells_per_pixel = io::cells_per_pixel_to_fit(layers.rows, layers.cols, 4096);
    io::write_png(o.png, io::render_hillshade(layers, ro));
    std::printf("export: %zu x %zu cells (%zu known) -> %s\n", layers.rows, layers.cols,
                layers.known, o.png.c_str());
  }
}

}  // namespace

void add_export_command(CLI::App& app) {
  auto o = std::make_shared<ExportOptions>();
  auto* cmd = app.add_subcommand("export", "A saved map's cells as .npy arrays or a PNG picture");
  cmd->add_option("file", o->file, "Map file (.burrow)")->required();
  cmd->add_option("--npy", o->npy,
                  "Heights as float32 .npy (rows along x, NaN unknown); variances go to "
                  "<name>_variance.npy");
  cmd->add_option("--png", o->png, "Hillshaded picture (+y up), at most 4096 pixels a side");
  cmd->add_option("--region", o->region, "Only the cells of X0 Y0 X1 Y1, metres")
      ->expected(4)
      ->allow_extra_args(false);
  cmd->callback([o] { run_export(*o); });
}

}  // namespace burrow::cli
