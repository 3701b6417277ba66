#include "burrow/report/outputs.h"

#include <algorithm>
#include <charconv>
#include <cstdio>
#include <fstream>
#include <stdexcept>

#include "burrow/io/map_render.h"
#include "burrow/io/png_image.h"
#include "burrow/report/report_html.h"

namespace burrow::report {

void write_layer_outputs(const io::MapLayers& layers, const std::filesystem::path& out_dir,
                         const MapPictureOverlay& overlay) {
  io::write_layers_npy(layers, out_dir / "map.npy", out_dir / "map_variance.npy");
  io::RenderOptions ro;
  ro.cells_per_pixel = io::cells_per_pixel_to_fit(layers.rows, layers.cols, 2048);
  ro.pixels_per_cell =
      std::max(1, 1024 / static_cast<int>(std::max<std::size_t>(
                             1, std::max(layers.rows, layers.cols) /
                                    static_cast<std::size_t>(ro.cells_per_pixel))));
  io::RgbImage image = io::render_hillshade(layers, ro);
  const double scale = static_cast<double>(ro.pixels_per_cell) / ro.cells_per_pixel;
  const double r = layers.resolution;
  auto px = [&](map::Point2 p) {
    return std::pair<double, double>{(p.x / r - layers.box.min.i) * scale,
                                     (static_cast<double>(layers.box.max.j) - p.y / r) * scale};
  };
  for (std::size_t k = 1; k < overlay.trajectory.size(); ++k) {
    const auto [x0, y0] = px(overlay.trajectory[k - 1]);
    const auto [x1, y1] = px(overlay.trajectory[k]);
    image.draw_line(static_cast<int>(x0), static_cast<int>(y0), static_cast<int>(x1),
                    static_cast<int>(y1), io::Rgb{230, 40, 40});
  }
  for (const auto& f : overlay.frontiers) {
    const auto [x, y] = px(f);
    image.fill_circle(x, y, 3.0, io::Rgb{255, 140, 0});
  }
  for (const auto& g : overlay.goals) {
    const auto [x, y] = px(g);
    image.fill_circle(x, y, 2.0, io::Rgb{255, 255, 255});
  }
  io::write_png(out_dir / "map.png", image);
}

std::string hex64(std::uint64_t v) {
  char b[32];
  std::snprintf(b, sizeof b, "%016llx", static_cast<unsigned long long>(v));
  return b;
}

std::optional<std::uint64_t> parse_hex64(std::string_view text) {
  if (text.empty() || text.size() > 16) return std::nullopt;
  std::uint64_t v = 0;
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), v, 16);
  if (error != std::errc() || end != text.data() + text.size()) return std::nullopt;
  return v;
}

nlohmann::json step_timings_json(const explore::StepTimings& timings) {
  nlohmann::json steps = nlohmann::json::object();
  timings.for_each([&](const char* name, const explore::Stats& s) {
    steps[name] = {
        {"mean_ms", s.mean()}, {"p95_ms", s.p95()}, {"max_ms", s.max()}, {"count", s.count()}};
  });
  return steps;
}

void write_report(const std::filesystem::path& out_dir, const nlohmann::json& report) {
  {
    std::ofstream out(out_dir / "report.json");
    out << report.dump(2) << "\n";
    if (!out) throw std::runtime_error("cannot write " + (out_dir / "report.json").string());
  }
  std::vector<std::uint8_t> png;
  if (std::ifstream in(out_dir / "map.png", std::ios::binary); in) {
    png.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  report::write_report_html(out_dir / "report.html", report, png);
}

}  // namespace burrow::report
