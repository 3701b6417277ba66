// `burrow info FILE`: what a saved map holds.
#include <cstdio>
#include <iostream>
#include <limits>
#include <memory>
#include <nlohmann/json.hpp>

#include "burrow/io/map_file.h"
#include "burrow/map/checksum.h"
#include "commands.h"
#include "saved_map.h"

namespace burrow::cli {
namespace {

struct InfoOptions {
  std::string file;
  bool json = false;
};

std::string hex(std::uint64_t v) {
  char b[32];
  std::snprintf(b, sizeof b, "%016llx", static_cast<unsigned long long>(v));
  return b;
}

void run_info(const InfoOptions& o) {
  if (!std::filesystem::exists(o.file)) throw UserError("no such file: " + o.file);
  io::MapFileInfo info;
  try {
    info = io::read_map_info(o.file);
  } catch (const io::FormatError& e) {
    throw UserError(e.what());
  }
  nlohmann::json j;
  j["file"] = o.file;
  j["version"] = info.version;
  j["resolution_m"] = info.resolution;
  j["file_bytes"] = info.file_size;
  j["known_cells"] = info.known_cells;
  j["tiles"] = info.tiles;
  j["known_area_m2"] = static_cast<double>(info.known_cells) * info.resolution * info.resolution;
  j["checksum"] = hex(info.stored_checksum);
  j["checksum_ok"] = info.checksum_ok;
  if (!info.checksum_ok) {
    // What the header claims is printed, but the cells of a damaged file are not read.
    if (o.json) {
      std::cout << j.dump(2) << std::endl;
    } else {
      std::printf("%s: map file version %u, %.4g m cells, %llu known cells (header)\n",
                  o.file.c_str(), info.version, info.resolution,
                  static_cast<unsigned long long>(info.known_cells));
    }
    throw UserError(o.file + ": checksum mismatch (stored " + hex(info.stored_checksum) +
                    ", computed " + hex(info.computed_checksum) + "): the file is damaged");
  }
  const SavedMap m = load_saved_map(o.file);
  float lo = std::numeric_limits<float>::infinity();
  float hi = -std::numeric_limits<float>::infinity();
  m.tree.for_each_known([&](map::CellIndex, const map::Cell& c) {
    lo = std::min(lo, c.height);
    hi = std::max(hi, c.height);
  });
  const double r = info.resolution;
  if (info.bounds) {
    const auto& b = *info.bounds;
    j["bounds_cells"] = {{"min_i", b.min.i},
                         {"min_j", b.min.j},
                         {"max_i", b.max.i},
                         {"max_j", b.max.j}};  // half-open
    j["bounds_m"] = {
        {"x0", b.min.i * r}, {"y0", b.min.j * r}, {"x1", b.max.i * r}, {"y1", b.max.j * r}};
    j["height_range_m"] = {lo, hi};
  }
  // The storage-independent checksum of the cells, as report.json's map.checksum.
  j["content_checksum"] = hex(map::content_checksum(m.tree));
  if (o.json) {
    std::cout << j.dump(2) << std::endl;
    return;
  }
  std::printf("file          %s\n", o.file.c_str());
  std::printf("version       %u\n", info.version);
  std::printf("resolution    %.6g m\n", r);
  std::printf("size          %llu bytes (%llu tiles of 8x8 cells)\n",
              static_cast<unsigned long long>(info.file_size),
              static_cast<unsigned long long>(info.tiles));
  std::printf("known cells   %llu (%.1f m2)\n", static_cast<unsigned long long>(info.known_cells),
              j["known_area_m2"].get<double>());
  if (info.bounds) {
    const auto& b = *info.bounds;
    std::printf("bounds        cells i [%d, %d) j [%d, %d), %lld x %lld\n", b.min.i, b.max.i,
                b.min.j, b.max.j, static_cast<long long>(b.rows()),
                static_cast<long long>(b.cols()));
    std::printf("              metres x [%.3f, %.3f) y [%.3f, %.3f)\n", b.min.i * r, b.max.i * r,
                b.min.j * r, b.max.j * r);
    std::printf("height range  %.3f .. %.3f m\n", static_cast<double>(lo), static_cast<double>(hi));
  } else {
    std::printf("bounds        (empty map)\n");
  }
  std::printf("checksum      file %s ok, content %s\n", hex(info.stored_checksum).c_str(),
              j["content_checksum"].get<std::string>().c_str());
}

}  // namespace

void add_info_command(CLI::App& app) {
  auto o = std::make_shared<InfoOptions>();
  auto* cmd = app.add_subcommand("info", "What a saved map file (.burrow) holds");
  cmd->add_option("file", o->file, "Map file")->required();
  cmd->add_flag("--json", o->json, "Print JSON");
  cmd->callback([o] { run_info(*o); });
}

}  // namespace burrow::cli
